// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "demo/demo_command.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

size_t triangles(const tinygltf::Model& m) {
  size_t n = 0;
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) n += m.accessors[size_t(p.indices)].count / 3;
  return n;
}

}  // namespace

TEST_CASE("bake writes a skinned, animated glTF with the skeleton kept", "[tools][bake]") {
  const std::string dir = test::temp_dir("bake_basic");
  const std::string in = test::write_figure(dir, 40);
  std::string output;
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--ratio", "0.1", "--report", dir + "/r.json"},
                            &output) == 0);
  const tinygltf::Model a = test::load_model(in), b = test::load_model(dir + "/out.glb");
  REQUIRE(a.nodes.size() == b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    CHECK(a.nodes[i].name == b.nodes[i].name);
    CHECK(a.nodes[i].children == b.nodes[i].children);
    CHECK(a.nodes[i].translation == b.nodes[i].translation);
  }
  REQUIRE(b.skins.size() == 1);
  CHECK(b.skins[0].joints == a.skins[0].joints);
  CHECK(b.animations.size() == a.animations.size());
  CHECK(b.animations[0].channels.size() == a.animations[0].channels.size());
  CHECK(b.materials.size() == a.materials.size());
  const double target = 0.1 * double(triangles(a));
  CHECK(std::fabs(double(triangles(b)) - target) <= 0.02 * target);
  // The report says what was done.
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  CHECK(r["method"] == "dsd");  // the default
  CHECK(r["placement"] == "optimal");
  CHECK(r["poses"]["count"] == 32);
  CHECK(r["triangles"]["before"] == triangles(a));
  CHECK(r["triangles"]["after"] == triangles(b));
  for (const char* phase : {"load", "pose_sampling", "weld", "quadrics", "collapse", "progressive", "level_errors", "stream_encode", "write"}) CHECK(r["seconds"][phase] >= 0);
  CHECK(r["meshes"][0]["reached_target"] == true);
  CHECK(output.find("poses:") != std::string::npos);  // progress on stderr
  // --json: the same report on standard output, parseable, with nothing else there.
  {
    std::string text;
    CHECK(test::run_shell(std::string("'") + POSELOD_BIN + "' bake '" + in + "' -o '" + dir +
                              "/j.glb' --ratio 0.1 --json 2>/dev/null",
                          &text) == 0);
    const nlohmann::json jr = nlohmann::json::parse(text);
    CHECK(jr["triangles"]["after"] == r["triangles"]["after"]);
    CHECK(jr["memory"]["estimated_peak_bytes"] > 0);
    CHECK(test::read_file(dir + "/j.glb") == test::read_file(dir + "/out.glb"));
  }
  // --quiet prints nothing on success.
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/q.glb", "--ratio", "0.2", "--quiet"}, &output) == 0);
  CHECK(output.empty());
}

TEST_CASE("bake output (glTF and stream) is byte-identical for 1, 2 and 8 threads and from run to run",
          "[tools][bake][determinism]") {
  const std::string dir = test::temp_dir("bake_threads");
  const std::string in = test::write_figure(dir, 32);
  for (const char* method : {"pose", "dsd"}) {
    for (const char* placement : {"optimal", "subset"}) {
      CAPTURE(method, placement);
      std::string output;
      const std::vector<std::string> common = {"bake", in, "--ratio", "0.15", "--method", method, "--placement", placement,
                                               "--quiet"};
      auto run = [&](const std::string& name, const char* threads) {
        std::vector<std::string> args = common;
        args.insert(args.end(), {"-o", dir + "/" + name + ".glb", "--stream", dir + "/" + name + ".plod", "--threads", threads});
        REQUIRE(test::run_poselod(args, &output) == 0);
      };
      run("t1", "1");
      run("t2", "2");
      run("t2b", "2");
      run("t8", "8");
      for (const char* ext : {".glb", ".plod"}) {
        CAPTURE(ext);
        const std::string t1 = test::read_file(dir + "/t1" + ext);
        CHECK(t1.size() > 1000);
        CHECK(t1 == test::read_file(dir + "/t2" + ext));
        CHECK(t1 == test::read_file(dir + "/t2b" + ext));
        CHECK(t1 == test::read_file(dir + "/t8" + ext));
      }
    }
  }
}

TEST_CASE("bake reports falling short of the target without failing", "[tools][bake]") {
  const std::string dir = test::temp_dir("bake_short");
  const std::string in = test::write_figure(dir, 24);
  std::string output;
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--ratio", "0.01", "--max-error", "0.0005",
                             "--report", dir + "/r.json"},
                            &output) == 0);
  CHECK(output.find("stopped at") != std::string::npos);
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  CHECK(r["meshes"][0]["reached_target"] == false);
  CHECK(r["meshes"][0]["max_error"] <= 0.0005);
}

TEST_CASE("bake simplifies static meshes with the bind pose and keeps byte weights exact", "[tools][bake]") {
  const std::string dir = test::temp_dir("bake_static");
  tinygltf::Model model;
  std::string error;
  REQUIRE(rig_to_gltf(make_figure(FigureOptions{32, 1}), &model, &error));
  // A second, unskinned node that instances a copy of the mesh; and byte weights.
  tinygltf::Mesh copy = model.meshes[0];
  copy.name = "prop";
  copy.primitives[0].attributes.erase("JOINTS_0");
  copy.primitives[0].attributes.erase("WEIGHTS_0");
  model.meshes.push_back(copy);
  tinygltf::Node node;
  node.name = "prop";
  node.mesh = 1;
  node.translation = {2, 0, 0};
  model.nodes.push_back(node);
  model.scenes[0].nodes.push_back(int(model.nodes.size() - 1));
  tinygltf::Accessor& w = model.accessors[size_t(model.meshes[0].primitives[0].attributes["WEIGHTS_0"])];
  {
    // Rewrite the float weights as normalized unsigned bytes in a new buffer view.
    const tinygltf::BufferView& view = model.bufferViews[size_t(w.bufferView)];
    const float* f = reinterpret_cast<const float*>(model.buffers[0].data.data() + view.byteOffset + w.byteOffset);
    std::vector<unsigned char> bytes(w.count * 4);
    for (size_t i = 0; i < w.count * 4; ++i) bytes[i] = (unsigned char)std::lround(f[i] * 255.0f);
    for (size_t v = 0; v < w.count; ++v) {  // make every vertex sum to 255 exactly
      int sum = 0;
      for (int k = 0; k < 4; ++k) sum += bytes[v * 4 + size_t(k)];
      bytes[v * 4] = (unsigned char)(bytes[v * 4] + (255 - sum));
    }
    tinygltf::BufferView nv;
    nv.buffer = 0;
    nv.byteOffset = model.buffers[0].data.size();
    nv.byteLength = bytes.size();
    model.buffers[0].data.insert(model.buffers[0].data.end(), bytes.begin(), bytes.end());
    model.bufferViews.push_back(nv);
    w.bufferView = int(model.bufferViews.size() - 1);
    w.byteOffset = 0;
    w.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    w.normalized = true;
  }
  REQUIRE(save_gltf(model, dir + "/in.glb", &error));
  std::string output;
  REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", dir + "/out.glb", "--ratio", "0.2", "--report",
                             dir + "/r.json"},
                            &output) == 0);
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  REQUIRE(r["meshes"].size() == 2);
  CHECK(r["meshes"][0]["method"] == "dsd");
  CHECK(r["meshes"][1]["method"] == "static");
  CHECK(r["meshes"][1]["skinned"] == false);
  const tinygltf::Model out = test::load_model(dir + "/out.glb");
  const tinygltf::Accessor& ow = out.accessors[size_t(out.meshes[0].primitives[0].attributes.at("WEIGHTS_0"))];
  REQUIRE(ow.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
  REQUIRE(ow.normalized);
  const tinygltf::BufferView& view = out.bufferViews[size_t(ow.bufferView)];
  const unsigned char* b = out.buffers[0].data.data() + view.byteOffset + ow.byteOffset;
  for (size_t v = 0; v < ow.count; ++v) CHECK(int(b[v * 4]) + b[v * 4 + 1] + b[v * 4 + 2] + b[v * 4 + 3] == 255);
  CHECK(out.meshes[1].primitives[0].attributes.count("JOINTS_0") == 0);
}

TEST_CASE("The command line explains itself and rejects bad usage", "[tools][cli]") {
  std::string output;
  CHECK(test::run_poselod({"--help"}, &output) == 0);
  CHECK(output.find("bake") != std::string::npos);
  CHECK(test::run_poselod({"bake", "--help"}, &output) == 0);
  for (const char* option : {"--ratio", "--triangles", "--max-error", "--method", "--placement", "--poses", "--seed",
                             "--sampler", "--pose-source", "--clips", "--pose-config", "--influences",
                             "--pose-flip-check", "--threads", "--report", "--quiet", "--max-memory", "--batch", "--stream",
                             "--lods", "-si"})
    CHECK(output.find(option) != std::string::npos);
  CHECK(test::run_poselod({"--version"}, &output) == 0);
  CHECK(output.find("poselod ") == 0);
  CHECK(test::run_poselod({"bake", "in.glb"}, &output) == 2);
  CHECK(output.find("-o") != std::string::npos);
  CHECK(test::run_poselod({"bake", "in.glb", "-o", "x.glb", "--ratio", "2"}, &output) == 2);
  CHECK(test::run_poselod({"bake", "in.glb", "-o", "x.glb", "--method", "magic"}, &output) == 2);
  CHECK(test::run_poselod({"bake", "in.glb", "-o", "x.glb", "--frobnicate"}, &output) == 2);
  CHECK(test::run_poselod({"frobnicate"}, &output) == 2);
  CHECK(test::run_poselod({"bake", "-i", "in.glb", "-o", "x.glb", "-si", "1.5"}, &output) == 2);
  CHECK(output.find("-si needs a number in (0, 1]") != std::string::npos);

  // gltfpack's -i and -si mean the same as the input argument and --ratio.
  const std::string dir = test::temp_dir("cli_aliases");
  const std::string in = test::write_figure(dir, 24);
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/a.glb", "--ratio", "0.2", "--method", "static", "--quiet"}, &output) == 0);
  REQUIRE(test::run_poselod({"bake", "-i", in, "-o", dir + "/b.glb", "-si", "0.2", "--method", "static", "--quiet"}, &output) ==
          0);
  CHECK(test::read_file(dir + "/a.glb") == test::read_file(dir + "/b.glb"));
}

namespace {

// A small skinned leg to bake, at DIR/leg.glb; its path.
std::string write_leg(const std::string& dir) {
  std::string error;
  if (!save_gltf(test::leg_model(8, 6), dir + "/leg.glb", &error)) FAIL(error);
  return dir + "/leg.glb";
}

// One error line, exit 1: what a refused command prints.
void check_refused(int code, const std::string& output, const std::string& expected) {
  CAPTURE(output);
  CHECK(code == 1);
  CHECK(output.rfind("poselod: error: ", 0) == 0);
  CHECK(std::count(output.begin(), output.end(), '\n') == 1);
  CHECK(output.find(expected) != std::string::npos);
}

}  // namespace

TEST_CASE("bake refuses outputs that are the input, by path or by file, and outputs that are one file",
          "[tools][bake][output-safety]") {
  const std::string dir = test::temp_dir("bake_same_file");
  const std::string in = write_leg(dir);
  const std::string original = test::read_file(in);
  REQUIRE(::link(in.c_str(), (dir + "/hard.glb").c_str()) == 0);
  REQUIRE(::symlink("leg.glb", (dir + "/soft.glb").c_str()) == 0);
  REQUIRE(::mkdir((dir + "/sub").c_str(), 0755) == 0);
  test::write_file(dir + "/poses.json", "{\"rules\": []}");
  std::string output;
  for (const std::string& out : {in, dir + "/./leg.glb", dir + "/sub/../leg.glb", dir + "/hard.glb", dir + "/soft.glb"}) {
    CAPTURE(out);
    check_refused(test::run_poselod({"bake", in, "-o", out}, &output), output,
                  "-o " + out + " is the same file as the input " + in + "; writing it would overwrite the input");
  }
  // `./leg.glb` and `leg.glb` from inside the folder.
  const std::string cd = "cd '" + dir + "' && '" + POSELOD_BIN + "' ";
  check_refused(test::run_shell(cd + "bake leg.glb -o ./leg.glb 2>&1", &output), output, "the same file as the input leg.glb");
  // The report, and the pose config (also read).
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--report", in}, &output), output,
                "--report " + in + " is the same file as the input");
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--pose-config", dir + "/poses.json", "--report",
                                   dir + "/sub/../poses.json"},
                                  &output),
                output, "is the same file as the input " + dir + "/poses.json");
  // Two outputs in one file.
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--report", dir + "/./out.glb"}, &output), output,
                "--report " + dir + "/./out.glb and -o " + dir + "/out.glb name the same file");
  check_refused(
      test::run_poselod({"bake", in, "-o", dir + "/out.gltf", "--stream", dir + "/s.plod", "--report", dir + "/sub/../s.plod"},
                        &output),
      output, "--report " + dir + "/sub/../s.plod and --stream " + dir + "/s.plod name the same file");
  // Nothing was written or changed.
  CHECK(test::read_file(in) == original);
  CHECK(test::read_file(dir + "/hard.glb") == original);
  CHECK(test::list_dir(dir) == std::vector<std::string>{"hard.glb", "leg.glb", "poses.json", "soft.glb", "sub"});
  CHECK(test::list_dir(dir + "/sub").empty());
}

TEST_CASE("bake checks every output's folder before it loads the input", "[tools][bake][output-safety]") {
  const std::string dir = test::temp_dir("bake_output_folder");
  const std::string in = write_leg(dir);
  test::write_file(dir + "/out.glb", "previous glb");
  test::write_file(dir + "/file.txt", "a file, not a folder");
  std::string output;
  // A folder that does not exist, for each output: found before loading, so an input that
  // cannot even be read is not what is reported.
  check_refused(test::run_poselod({"bake", dir + "/not_a_model.glb", "-o", dir + "/missing/out.glb"}, &output), output,
                "-o " + dir + "/missing/out.glb: the folder '" + dir + "/missing' does not exist");
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--stream", dir + "/missing/out.plod"}, &output),
                output, "--stream " + dir + "/missing/out.plod: the folder '" + dir + "/missing' does not exist");
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--report", dir + "/missing/r.json"}, &output), output,
                "--report " + dir + "/missing/r.json: the folder '" + dir + "/missing' does not exist");
  // A path through a file, and a folder given as the output.
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/file.txt/out.glb"}, &output), output,
                "-o " + dir + "/file.txt/out.glb: '" + dir + "/file.txt' is not a folder");
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/file.txt/sub/out.glb"}, &output), output,
                "the folder '" + dir + "/file.txt/sub' cannot exist: part of its path is a file");
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/sub.glb/", "--quiet"}, &output), output, "is a folder");
  REQUIRE(::mkdir((dir + "/folder.glb").c_str(), 0755) == 0);
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/folder.glb"}, &output), output,
                "-o " + dir + "/folder.glb is a folder; the output needs a file name");
  // A folder that exists but takes no new file. As root, permissions do not stop writing, so a
  // read-only folder is only tried as another user; /sys takes no new file even from root (where
  // the test can create one there itself, the check is skipped).
  std::string locked = dir + "/locked";
  REQUIRE(::mkdir(locked.c_str(), 0555) == 0);
  if (::geteuid() == 0) locked = "/sys";
  std::string probe = locked + "/.probe-XXXXXX";
  const int fd = ::mkstemp(&probe[0]);
  if (fd >= 0) {
    ::close(fd);
    ::unlink(probe.c_str());
    WARN("a file can be created in " + locked + "; the unwritable folder is not tried");
  } else {
    check_refused(test::run_poselod({"bake", in, "-o", locked + "/out.glb"}, &output), output,
                  "-o " + locked + "/out.glb: cannot create files in the folder '" + locked + "' (");
  }
  if (locked != "/sys") CHECK(test::list_dir(locked).empty());
  // The previous output is untouched, and nothing else was written.
  CHECK(test::read_file(dir + "/out.glb") == "previous glb");
  CHECK(test::list_dir(dir) == std::vector<std::string>{"file.txt", "folder.glb", "leg.glb", "locked", "out.glb"});
  CHECK(test::list_dir(dir + "/folder.glb").empty());
}

TEST_CASE("bake refuses output names of formats it does not write", "[tools][bake][output-safety]") {
  const std::string dir = test::temp_dir("bake_output_names");
  const std::string in = write_leg(dir);
  std::string output;
  for (const char* name : {"out.obj", "out.fbx", "out.glb.bak", "out", "out.plod"}) {
    CAPTURE(name);
    const std::string out = dir + "/" + name;
    const int code = test::run_poselod({"bake", in, "-o", out}, &output);
    const std::string dot = std::strchr(name, '.') ? std::string(std::strrchr(name, '.')) : std::string();
    check_refused(code, output,
                  "-o " + out + ": bake writes .glb or .gltf files, " +
                      (dot.empty() ? std::string("and this name has no extension") : "not " + dot));
  }
  check_refused(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--stream", dir + "/out.glb.stream"}, &output), output,
                "--stream " + dir + "/out.glb.stream: bake writes .plod files, not .stream");
  CHECK(test::list_dir(dir) == std::vector<std::string>{"leg.glb"});
  // Either case is the same extension: an upper-case name is written (binary, as .glb says).
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/OUT.GLB", "--stream", dir + "/OUT.PLOD", "--quiet"}, &output) == 0);
  CHECK(test::read_file(dir + "/OUT.GLB").compare(0, 4, "glTF") == 0);
  CHECK(test::read_file(dir + "/OUT.PLOD").compare(0, 4, "PLOD") == 0);
}

namespace {

// Option names (-x, --name) in a text: a '-' that starts a word, then a letter.
std::set<std::string> options_in(const std::string& text) {
  static const std::regex option(R"((^|[^A-Za-z0-9_-])(--?[A-Za-z][A-Za-z0-9-]*))");
  std::set<std::string> out;
  for (std::sregex_iterator it(text.begin(), text.end(), option), end; it != end; ++it) out.insert((*it)[2]);
  return out;
}

// Whether `word` appears in `text` as a word of its own (not inside "pose-aware").
bool has_word(const std::string& text, const std::string& word) {
  return std::regex_search(text, std::regex("(^|[^A-Za-z0-9_-])" + word + "($|[^A-Za-z0-9_-])"));
}

}  // namespace

TEST_CASE("Every command's --help lists the options its parser accepts, and only those", "[tools][cli]") {
  // The help is written from the option declarations (cli/command_line.h), so it lists what the
  // parser accepts; check that each listed option is known and an undeclared one is not.
  for (const std::string command : {"bake", "view", "measure", "preview", "inspect", "demo"}) {
    CAPTURE(command);
    std::string help;
    REQUIRE(test::run_poselod({command, "--help"}, &help) == 0);
    REQUIRE(test::run_poselod({command, "-h"}, &help) == 0);
    const std::set<std::string> listed = options_in(help);
    REQUIRE(listed.size() >= 1);
    CHECK(listed.count("--help") == 0);  // every command's; the top-level help says so
    if (command != "demo")  // demo runs when its options parse
      for (const std::string& option : listed) {
        CAPTURE(option);
        std::string output;
        test::run_poselod({command, option}, &output);
        CHECK(output.find("unknown option") == std::string::npos);
      }
    std::string output;
    CHECK(test::run_poselod({command, "--frobnicate"}, &output) == 2);
    CHECK(output == "poselod: error: unknown option '--frobnicate' (see poselod " + command + " --help)\n");
  }

  // The top-level help lists the commands main dispatches, and says which methods the demo bakes.
  std::string help;
  REQUIRE(test::run_poselod({"--help"}, &help) == 0);
  const std::string main_source = test::read_file(std::string(POSELOD_SOURCE_DIR) + "/tools/cli/main.cpp");
  std::set<std::string> dispatched, listed;
  static const std::regex command_compare(R"re(\{"([a-z]+)", ")re");  // the entries of kCommands
  for (std::sregex_iterator it(main_source.begin(), main_source.end(), command_compare), end; it != end; ++it)
    dispatched.insert((*it)[1]);
  const size_t commands_at = help.find("commands:\n");
  REQUIRE(commands_at != std::string::npos);
  const std::string command_list = help.substr(commands_at, help.find("\n\n", commands_at) - commands_at);
  static const std::regex command_line(R"(\n  ([a-z]+) )");
  for (std::sregex_iterator line(command_list.begin(), command_list.end(), command_line), last; line != last; ++line)
    listed.insert((*line)[1]);
  CHECK(listed == dispatched);
  const size_t demo_at = command_list.find("\n  demo ");
  REQUIRE(demo_at != std::string::npos);
  const std::string demo_entry = command_list.substr(demo_at);
  std::string demo_help;
  REQUIRE(test::run_poselod({"demo", "--help"}, &demo_help) == 0);
  std::set<Method> baked(demo_methods().begin(), demo_methods().end());
  CHECK(baked.size() == demo_methods().size());
  for (Method m : {Method::kDsd, Method::kPose, Method::kStatic}) {
    CAPTURE(to_string(m));
    CHECK(has_word(demo_entry, to_string(m)) == (baked.count(m) > 0));
    CHECK((demo_help.find(std::string("DIR/figure_") + to_string(m) + ".glb") != std::string::npos) == (baked.count(m) > 0));
  }
}

TEST_CASE("docs/cli.md's bake table lists exactly the options of poselod bake --help", "[tools][cli]") {
  // Every option table of docs/cli.md ("| option | default | meaning |"), each checked against the
  // --help of the command named last before it ("`poselod COMMAND ..."); the bake table must be one.
  const std::string doc = test::read_file(std::string(POSELOD_SOURCE_DIR) + "/docs/cli.md");
  std::set<std::string> tables;
  for (size_t header = doc.find("| option | default | meaning |"); header != std::string::npos;
       header = doc.find("| option | default | meaning |", header + 1)) {
    const size_t named = doc.rfind("`poselod ", header);
    REQUIRE(named != std::string::npos);
    const std::string command = doc.substr(named + 9, doc.find_first_of(" `", named + 9) - named - 9);
    CAPTURE(command);
    tables.insert(command);
    const size_t end = doc.find("\n\n", header);
    REQUIRE(end != std::string::npos);
    // The first cell of each row names the option and its short form.
    std::set<std::string> documented;
    std::istringstream rows(doc.substr(header, end - header));
    std::string row;
    int row_count = 0;
    while (std::getline(rows, row)) {
      if (row.compare(0, 3, "| `") != 0) continue;
      ++row_count;
      const std::set<std::string> named_options = options_in(row.substr(0, row.find(" | ")));
      CAPTURE(row);
      CHECK(!named_options.empty());
      documented.insert(named_options.begin(), named_options.end());
    }
    if (command == "bake") CHECK(row_count >= 30);
    std::string help;
    REQUIRE(test::run_poselod({command, "--help"}, &help) == 0);
    CHECK(documented == options_in(help));
  }
  CHECK(tables.count("bake") == 1);
}
