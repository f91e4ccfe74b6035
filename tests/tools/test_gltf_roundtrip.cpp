// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cstring>

#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "support/test_support.h"

using namespace poselod;

TEST_CASE("A procedural rig survives glTF write, read and re-export", "[tools][gltf]") {
  const ProceduralRig rig = make_figure(FigureOptions{24, 1});
  const std::string dir = test::temp_dir("roundtrip");
  std::string error;
  for (const char* name : {"/figure.glb", "/figure.gltf"}) {
    CAPTURE(name);
    REQUIRE(write_rig_gltf(rig, dir + name, &error));
    tinygltf::Model model;
    std::vector<std::string> warnings;
    REQUIRE(load_gltf(dir + name, &model, &error, &warnings));
    ImportedScene scene;
    REQUIRE(import_scene(model, &scene, &error));
    REQUIRE(scene.meshes.size() == 1);
    const SkinnedMesh& m = scene.meshes[0].geometry;
    CHECK(m.x == rig.mesh.x);
    CHECK(m.indices == rig.mesh.indices);
    CHECK(m.weights[0] == rig.mesh.weights[0]);
    CHECK(m.joints[1] == rig.mesh.joints[1]);
    CHECK(m.influence_count == 4);
    CHECK(scene.skeleton.nodes.size() == rig.skeleton.nodes.size() + 1);  // plus the mesh node
    for (size_t i = 0; i < rig.skeleton.nodes.size(); ++i) CHECK(scene.skeleton.nodes[i].name == rig.skeleton.nodes[i].name);
    REQUIRE(scene.clips.size() == rig.clips.size());
    CHECK(scene.clips[1].channels.size() == rig.clips[1].channels.size());
    CHECK(scene.clips[1].channels[0].values == rig.clips[1].channels[0].values);

    // Re-export with the geometry unchanged: the same mesh comes back.
    tinygltf::Model out;
    REQUIRE(export_scene(model, scene, {m}, &out, &error, &warnings));
    REQUIRE(save_gltf(out, dir + "/again.glb", &error));
    tinygltf::Model again;
    REQUIRE(load_gltf(dir + "/again.glb", &again, &error, &warnings));
    ImportedScene scene2;
    REQUIRE(import_scene(again, &scene2, &error));
    CHECK(scene2.meshes[0].geometry.x == m.x);
    CHECK(scene2.meshes[0].geometry.indices == m.indices);
    CHECK(scene2.meshes[0].geometry.attributes[0].values == m.attributes[0].values);
    CHECK(again.accessors.size() == model.accessors.size());  // nothing orphaned, nothing lost
  }
}

TEST_CASE("Export embeds images given by URI and keeps images in buffer views", "[tools][gltf]") {
  const ProceduralRig rig = make_leg();
  tinygltf::Model model;
  std::string error;
  REQUIRE(rig_to_gltf(rig, &model, &error));
  // A 1x1 PNG next to the file, referenced by URI.
  const unsigned char png[] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, 'I', 'H', 'D', 'R', 0, 0, 0, 1,
                               0, 0, 0, 1, 8, 6, 0, 0, 0, 0x1f, 0x15, 0xc4, 0x89, 0, 0, 0, 13, 'I', 'D', 'A', 'T',
                               0x78, 0x9c, 0x63, 0xf8, 0xcf, 0xc0, 0xf0, 0x1f, 0, 5, 0, 1, 0xff, 0x89, 0x99, 0x3d,
                               0x1d, 0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  const std::string dir = test::temp_dir("images");
  test::write_file(dir + "/skin.png", std::string(reinterpret_cast<const char*>(png), sizeof(png)));
  tinygltf::Image image;
  image.uri = "skin.png";
  model.images.push_back(image);
  tinygltf::Texture texture;
  texture.source = 0;
  model.textures.push_back(texture);
  model.materials[0].pbrMetallicRoughness.baseColorTexture.index = 0;
  REQUIRE(save_gltf(model, dir + "/leg.gltf", &error));

  tinygltf::Model loaded;
  std::vector<std::string> warnings;
  REQUIRE(load_gltf(dir + "/leg.gltf", &loaded, &error, &warnings));
  ImportedScene scene;
  REQUIRE(import_scene(loaded, &scene, &error));
  tinygltf::Model out;
  REQUIRE(export_scene(loaded, scene, {scene.meshes[0].geometry}, &out, &error, &warnings));
  REQUIRE(out.images.size() == 1);
  CHECK(out.images[0].uri.empty());
  CHECK(out.images[0].mimeType == "image/png");
  REQUIRE(out.images[0].bufferView >= 0);
  const tinygltf::BufferView& view = out.bufferViews[size_t(out.images[0].bufferView)];
  CHECK(view.byteLength == sizeof(png));
  CHECK(std::memcmp(out.buffers[0].data.data() + view.byteOffset, png, sizeof(png)) == 0);
  // Round trip through GLB keeps the same bytes.
  REQUIRE(save_gltf(out, dir + "/leg.glb", &error));
  tinygltf::Model again;
  REQUIRE(load_gltf(dir + "/leg.glb", &again, &error, &warnings));
  const tinygltf::BufferView& v2 = again.bufferViews[size_t(again.images[0].bufferView)];
  CHECK(std::memcmp(again.buffers[0].data.data() + v2.byteOffset, png, sizeof(png)) == 0);
}
