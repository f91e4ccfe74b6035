// SPDX-License-Identifier: MIT
// `poselod bake --batch`: many files, past bad ones, with a summary and an exit code that says
// whether all succeeded; and the --max-memory limit that refuses a bake before allocating.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>

#include "gltf/gltf_io.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

void write_leg(const std::string& path, size_t rings) {
  std::string error;
  REQUIRE(save_gltf(test::leg_model(rings, 6), path, &error));
}

void make_dir(const std::string& path) { REQUIRE(std::system(("mkdir -p '" + path + "'").c_str()) == 0); }

size_t count(const std::string& haystack, const std::string& needle) {
  size_t n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("Batch over a folder bakes every glTF, goes on past a bad one and says which failed", "[tools][batch]") {
  const std::string dir = test::temp_dir("batch_folder");
  make_dir(dir + "/in");
  write_leg(dir + "/in/a_leg.glb", 6);
  write_leg(dir + "/in/b_leg.gltf", 8);
  test::write_file(dir + "/in/c_broken.glb", "glTF but not really");
  test::write_file(dir + "/in/notes.txt", "not a model, not an input");
  std::string output;
  const int code = test::run_poselod(
      {"bake", "--batch", dir + "/in", "-o", dir + "/out", "--stream", dir + "/plod", "--report", dir + "/json",
       "--method", "pose", "--poses", "8", "--ratio", "0.3"},
      &output);
  CAPTURE(output);
  CHECK(code == 1);  // one file failed
  CHECK(output.find("batch: 2 of 3 files baked, 1 failed") != std::string::npos);
  CHECK(output.find("failed: " + dir + "/in/c_broken.glb: not a readable glTF") != std::string::npos);
  CHECK(output.find("[3/3] FAILED") != std::string::npos);
  for (const char* name : {"a_leg", "b_leg"}) {
    CAPTURE(name);
    const tinygltf::Model m = test::load_model(dir + "/out/" + name + ".glb");
    CHECK(m.meshes.size() == 1);
    CHECK(test::file_exists(dir + "/plod/" + std::string(name) + ".plod"));
    CHECK(test::file_exists(dir + "/json/" + std::string(name) + ".json"));
  }
  CHECK_FALSE(test::file_exists(dir + "/out/c_broken.glb"));
  CHECK(test::list_dir(dir + "/out").size() == 2);  // nothing else, no temporary files

  // Each output equals the one a single bake writes.
  REQUIRE(test::run_poselod({"bake", dir + "/in/a_leg.glb", "-o", dir + "/single.glb", "--stream", dir + "/single.plod",
                             "--method", "pose", "--poses", "8", "--ratio", "0.3", "--quiet"},
                            &output) == 0);
  CHECK(test::read_file(dir + "/single.glb") == test::read_file(dir + "/out/a_leg.glb"));
  CHECK(test::read_file(dir + "/single.plod") == test::read_file(dir + "/plod/a_leg.plod"));
}

TEST_CASE("Batch list: comments, relative names, missing files and name clashes", "[tools][batch]") {
  const std::string dir = test::temp_dir("batch_list");
  make_dir(dir + "/assets/sub");
  write_leg(dir + "/assets/leg.glb", 6);
  write_leg(dir + "/assets/sub/leg.glb", 7);  // same output name as the first
  write_leg(dir + "/assets/sub/other.glb", 6);
  test::write_file(dir + "/assets/list.txt",
                   "# characters for the night build\n"
                   "leg.glb\n"
                   "\n"
                   "   sub/other.glb   \n"
                   "sub/leg.glb\n"
                   "missing.glb\n" +
                       dir + "/assets/sub/other.gltf.txt\n");
  std::string output;
  const int code = test::run_poselod(
      {"bake", "--batch", dir + "/assets/list.txt", "-o", dir + "/out", "--method", "static", "--quiet"}, &output);
  CAPTURE(output);
  CHECK(code == 1);
  CHECK(output.find("batch: 2 of 5 files baked, 3 failed") != std::string::npos);
  CHECK(output.find("sub/leg.glb: its output name 'leg.glb' is taken by an earlier input") != std::string::npos);
  CHECK(output.find("missing.glb: cannot open file") != std::string::npos);
  CHECK(output.find("other.gltf.txt: not a .glb or .gltf file name") != std::string::npos);
  CHECK(count(output, "failed: ") == 3);
  CHECK(test::file_exists(dir + "/out/leg.glb"));
  CHECK(test::file_exists(dir + "/out/other.glb"));
  CHECK(output.find("[1/5]") == std::string::npos);  // --quiet: only the summary

  // All good: exit code 0.
  test::write_file(dir + "/assets/good.txt", "leg.glb\nsub/other.glb\n");
  CHECK(test::run_poselod({"bake", "--batch", dir + "/assets/good.txt", "-o", dir + "/out2", "--method", "static", "--quiet"},
                          &output) == 0);
  CHECK(output.find("batch: 2 of 2 files baked, 0 failed") != std::string::npos);
}

TEST_CASE("Batch usage errors", "[tools][batch]") {
  const std::string dir = test::temp_dir("batch_usage");
  make_dir(dir + "/empty");
  std::string output;
  CHECK(test::run_poselod({"bake", "--batch", dir + "/empty", "-o", dir + "/out"}, &output) == 1);
  CHECK(output.find("names no .glb or .gltf file") != std::string::npos);
  CHECK(test::run_poselod({"bake", "--batch", dir + "/nothing.txt", "-o", dir + "/out"}, &output) == 1);
  CHECK(output.find("cannot open the batch list") != std::string::npos);
  CHECK(test::run_poselod({"bake", "--batch", dir + "/empty", "x.glb", "-o", dir + "/out"}, &output) == 2);
  CHECK(test::run_poselod({"bake", "--batch", dir + "/empty"}, &output) == 2);
  CHECK(output.find("output folder") != std::string::npos);
}

TEST_CASE("Memory limit: a bake estimated above --max-memory is refused before allocating", "[tools][memory]") {
  const std::string dir = test::temp_dir("max_memory");
  const std::string in = test::write_figure(dir, 48);
  std::string output;
  // Far too little: refused with the estimate and the limit named.
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/out.glb", "--max-memory", "2M", "--quiet"}, &output) == 1);
  CAPTURE(output);
  CHECK(output.find("more than the memory limit of 2 MB (--max-memory") != std::string::npos);
  CHECK(std::count(output.begin(), output.end(), '\n') == 1);
  CHECK_FALSE(test::file_exists(dir + "/out.glb"));
  // dsd keeps a quadric per pose: the same limit that fits the pose method refuses dsd with 256 poses.
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/pose.glb", "--max-memory", "200M", "--method", "pose", "--quiet"},
                          &output) == 0);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/dsd.glb", "--max-memory", "200M", "--method", "dsd", "--poses", "4096",
                           "--quiet"},
                          &output) == 1);
  CHECK(output.find("memory limit") != std::string::npos);
  // Bad sizes are usage errors.
  for (const char* bad : {"0", "12Q", "-5M", "G", "1.2.3G"}) {
    CAPTURE(bad);
    CHECK(test::run_poselod({"bake", in, "-o", dir + "/x.glb", "--max-memory", bad}, &output) == 2);
  }
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/ok.glb", "--max-memory", "1.5GiB", "--quiet"}, &output) == 0);
}

TEST_CASE("A bake killed halfway leaves the previous outputs untouched", "[tools][output-safety]") {
  const std::string dir = test::temp_dir("killed");
  const std::string in = test::write_figure(dir, 96);
  test::write_file(dir + "/out.glb", "previous glb");
  test::write_file(dir + "/out.plod", "previous plod");
  // The bake's progress on a pipe; SIGKILL (no handler runs, nothing can tidy up) once it says it
  // is collapsing: past the load and the quadrics, before anything is written.
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    const std::string out = dir + "/out.glb", plod = dir + "/out.plod";
    ::execl(POSELOD_BIN, POSELOD_BIN, "bake", in.c_str(), "-o", out.c_str(), "--stream", plod.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string said;
  char buf[4096];
  bool collapsing = false;
  for (ssize_t n; !collapsing && (n = ::read(fds[0], buf, sizeof(buf))) > 0;) {
    said.append(buf, size_t(n));
    collapsing = said.find(" collapse ") != std::string::npos;
  }
  CAPTURE(said);
  REQUIRE(collapsing);  // the bake got that far (it ends its output only after writing)
  REQUIRE(::kill(child, SIGKILL) == 0);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  ::close(fds[0]);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);
  CHECK(test::read_file(dir + "/out.glb") == "previous glb");
  CHECK(test::read_file(dir + "/out.plod") == "previous plod");
}

TEST_CASE("A bake interrupted while its outputs are staged leaves no temporary files", "[tools][output-safety]") {
  const std::string dir = test::temp_dir("interrupted_staging");
  test::write_file(dir + "/out.glb", "previous glb");
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    CAPTURE(sig);
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {  // as `poselod bake` does, then the signal arrives between stage() and commit()
      remove_temporaries_on_signals();
      StagedFiles files;
      std::string error;
      if (!files.stage(dir + "/out.glb", std::string(100000, 'g'), &error) ||
          !files.stage(dir + "/out.plod", std::string(50000, 'p'), &error))
        _exit(3);
      std::raise(sig);
      _exit(4);  // not reached: the handler ends the process by the signal
    }
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == sig);
    CHECK(test::read_file(dir + "/out.glb") == "previous glb");
    const std::vector<std::string> left = test::list_dir(dir);
    CHECK(left == std::vector<std::string>{"out.glb"});
  }
}

TEST_CASE("Batch refuses, before the first bake, outputs that would overwrite its inputs", "[tools][batch][output-safety]") {
  const std::string dir = test::temp_dir("batch_same_file");
  make_dir(dir + "/in");
  write_leg(dir + "/in/a_leg.glb", 6);
  write_leg(dir + "/in/b_leg.gltf", 6);
  const std::string a = test::read_file(dir + "/in/a_leg.glb");
  std::string output;
  // -o naming the inputs' folder: a_leg.glb would be baked over itself (b_leg.gltf would not).
  int code = test::run_poselod({"bake", "--batch", dir + "/in", "-o", dir + "/in", "--method", "static"}, &output);
  CAPTURE(output);
  CHECK(code == 1);
  CHECK(output.rfind("poselod: error: batch: the output " + dir + "/in/a_leg.glb would overwrite the input " + dir +
                         "/in/a_leg.glb; choose output folders that hold no input\n",
                     0) == 0);
  CHECK(std::count(output.begin(), output.end(), '\n') == 1);  // nothing baked, no summary
  // The same through another spelling of the folder.
  code = test::run_poselod({"bake", "--batch", dir + "/in", "-o", dir + "/in/../in/", "--method", "static"}, &output);
  CHECK(code == 1);
  CHECK(output.find("would overwrite the input " + dir + "/in/a_leg.glb") != std::string::npos);
  CHECK(test::read_file(dir + "/in/a_leg.glb") == a);
  CHECK(test::list_dir(dir + "/in") == std::vector<std::string>{"a_leg.glb", "b_leg.gltf"});
  // An output folder that cannot be made: refused before any bake, with the folder named.
  test::write_file(dir + "/file.txt", "a file");
  code = test::run_poselod({"bake", "--batch", dir + "/in", "-o", dir + "/out", "--stream", dir + "/file.txt/plod"}, &output);
  CHECK(code == 1);
  CHECK(output.find("cannot create the stream folder '" + dir + "/file.txt/plod'") != std::string::npos);
  CHECK(output.find("batch:") == std::string::npos);
  CHECK(test::list_dir(dir + "/out").empty());
}
