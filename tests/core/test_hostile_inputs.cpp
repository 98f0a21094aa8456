// Issue 24's hostile inputs to core's readers and writers (docs/robustness.md "Hostile input, third
// pass"): JSON nested past the limit or with a key given twice, parse errors that would echo a
// file's bytes, clouds whose rows disagree with their header, implausible camera intrinsics,
// control characters in exports, and the file helpers of safe_files.h.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/camera_file.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/grasp_pool_io.h"
#include "palpate/core/hand_geometry.h"
#include "palpate/core/method_params.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/scene.h"
#include "temp_dir.h"

namespace palpate {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class HostileInputs : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& bytes) {
    const std::string path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  // A valid probe file's text ("palpate probe 1"), for edits.
  std::string probeText() {
    ProbeFile probe;
    probe.observation.grasp_id = 203;
    probe.observation.ok = false;
    probe.observation.fault_step = "approach";
    probe.observation.fault = "no IK solution";
    probe.device = "@";  // a marker for edits
    const std::string path = dir_ / "valid_probe.json";
    writeProbeFile(path, probe);
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // Every JSON reader of core, by the name of what it reads.
  std::vector<std::pair<std::string, std::function<void(const std::string&)>>> readers() {
    const std::string pool = write("pool.json", R"({"grasps": [{"id": 1, "position": [0, 0, 0.1],
                         "quaternion_wxyz": [1, 0, 0, 0], "width": 0.05}]})");
    return {
        {"probe", [](const std::string& p) { readProbeFile(p, std::nullopt); }},
        {"plan", [](const std::string& p) { readExecutionPlan(p); }},
        {"pool", [](const std::string& p) { loadGraspPool(p); }},
        {"selection", [](const std::string& p) { loadSelectionIds(p); }},
        {"grasp set", [pool](const std::string& p) { loadGraspSet(p, pool, "human grasp"); }},
        {"tactile poses", [](const std::string& p) { loadTactilePoses(p); }},
        {"camera", [](const std::string& p) { readCameraFile(p); }},
        {"pose", [](const std::string& p) { loadPose(p); }},
        {"hand geometry", [](const std::string& p) { loadHandGeometry(p); }},
    };
  }
  testing::TempDir dir_{"palpate-hostile-inputs"};
};

// C1: '[' x 200000 (and '{"a":' x 100000, and a probe whose device field is that deep) overflowed
// the stack in nlohmann's recursive copy: SIGSEGV in import-probes, compare --probes and a waiting
// study run.
TEST_F(HostileInputs, JsonNestedTooDeepIsRefusedByEveryReader) {
  const std::string arrays = std::string(200000, '[') + std::string(200000, ']');
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"a\":";
  objects += "0" + std::string(100000, '}');
  std::string deep_device = probeText();
  deep_device.replace(deep_device.find("\"@\""), 3, arrays);
  for (const auto& [what, read] : readers()) {
    for (const std::string* text : std::vector<const std::string*>{&arrays, &objects}) {
      const std::string path = write(what + "_deep.json", *text);
      const std::string e = errorOf([&] { read(path); });
      EXPECT_THAT(e, HasSubstr("nested too deep")) << what;
      EXPECT_THAT(e, HasSubstr(path)) << what;
    }
  }
  const std::string path = write("probe_deep_device.json", deep_device);
  EXPECT_THAT(errorOf([&] { readProbeFile(path, std::nullopt); }),
              HasSubstr("nested too deep: more than 64 levels (under 'device"));
  // A probe folder read by `import-probes` or a waiting run: refused, not left as "being written".
  ExecutionPlan plan;
  plan.trial_key = "T1";
  const std::string folder = dir_ / "probes";
  fs::create_directories(folder);
  fs::copy_file(path, folder + "/probe_203.json");
  EXPECT_THAT(errorOf([&] { readProbeFolder(folder, plan, {}, true); }),
              HasSubstr("nested too deep"));
}

// S4: {"grasp_id": 99999, "grasp_id": 203} was read as grasp 203 (the last one won).
TEST_F(HostileInputs, AKeyGivenTwiceIsRefusedByEveryReader) {
  std::string probe = probeText();
  probe.replace(probe.find("\"grasp_id\": 203"), 15, "\"grasp_id\": 99999, \"grasp_id\": 203");
  const std::string path = write("probe_203.json", probe);
  const std::string e = errorOf([&] { readProbeFile(path, std::nullopt); });
  EXPECT_THAT(e, HasSubstr("gives the key 'grasp_id' twice in one object (at the top level)"));
  EXPECT_THAT(e, HasSubstr(path));
  for (const auto& [what, read] : readers()) {
    const std::string p =
        write(what + "_twice.json", R"({"grasps": [{"id": 1, "id": 2}], "units": "m"})");
    EXPECT_THAT(errorOf([&] { read(p); }),
                HasSubstr("gives the key 'id' twice in one object (under 'grasps[0]')"))
        << what;
  }
  // Where the keys differ only in a later level, nothing is refused: {"a": {"b": 1}, "c": {"b":
  // 2}}.
  EXPECT_TRUE(parseJsonText(R"({"a": {"b": 1}, "c": {"b": 2}})").problem.empty());
}

// U6: "last read: 'r'" (from /etc/passwd) and a raw 0xFF byte (a UTF-16 file) were echoed.
TEST_F(HostileInputs, AJsonParseErrorEchoesNoByteOfTheFile) {
  const std::string passwd = write("passwd.json", "root:x:0:0:root:/root:/bin/bash\n");
  std::string e = errorOf([&] { readProbeFile(passwd, std::nullopt); });
  EXPECT_THAT(e, HasSubstr("is not valid JSON (parse error at line 1, column 1"));
  EXPECT_THAT(e, Not(HasSubstr("last read")));
  EXPECT_THAT(e, Not(HasSubstr("'r'")));
  EXPECT_THAT(e, Not(HasSubstr("root:")));
  const std::string utf16 = write("utf16.json", std::string("\xff\xfe{\0\"\0", 6));
  e = errorOf([&] { readExecutionPlan(utf16); });
  EXPECT_THAT(e, HasSubstr("looks like UTF-16"));
  EXPECT_EQ(e.find('\xff'), std::string::npos) << e;
  for (const auto& [what, read] : readers()) {
    e = errorOf([&] { read(passwd); });
    EXPECT_THAT(e, Not(HasSubstr("root:"))) << what << ": " << e;
    EXPECT_THAT(e, Not(HasSubstr("last read"))) << what << ": " << e;
  }
}

// S1: POINTS 10 over 3000 rows was read as 10 points, exit 0.
TEST_F(HostileInputs, AnAsciiPcdWithMoreRowsThanPointsIsRefused) {
  std::string pcd =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\n"
      "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\nDATA ascii\n";
  for (int i = 0; i < 3000; ++i) pcd += std::to_string(i * 1e-4) + " 0.01 0.02\n";
  const std::string path = write("rows.pcd", pcd);
  EXPECT_THAT(errorOf([&] { loadCloud(path); }),
              HasSubstr("3000 ascii data rows, but POINTS says 10"));
}

// U8: a PLY with text rows got "(empty capture?)".
TEST_F(HostileInputs, AnAsciiPlyWithTextRowsIsRefusedNamingTheRow) {
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\nlorem ipsum dolor\n1 1 1\n";
  const std::string path = write("text.ply", ply);
  const std::string e = errorOf([&] { loadCloud(path); });
  EXPECT_THAT(e, HasSubstr("ascii PLY vertex row 2 (line 9) is not 3 numbers"));
  EXPECT_THAT(e, Not(HasSubstr("empty capture")));
  EXPECT_THAT(e, Not(HasSubstr("lorem")));
}

// S2: depth.fx 1e308 was accepted; every point collapsed onto a line.
TEST_F(HostileInputs, ImplausibleIntrinsicsAreRefusedNamingTheField) {
  const auto camera = [&](const std::string& depth) {
    const std::string path = write("camera.json", R"({"depth": )" + depth + "}");
    return errorOf([&] { readCameraFile(path); });
  };
  std::string e =
      camera(R"({"width": 480, "height": 270, "fx": 1e308, "fy": 360, "cx": 240, "cy": 135})");
  EXPECT_THAT(e, HasSubstr("depth: fx = 1e+308 is invalid"));
  EXPECT_THAT(e, HasSubstr("[24, 9600] px"));
  e = camera(R"({"width": 480, "height": 270, "fx": 360, "fy": 360, "cx": 4800, "cy": 135})");
  EXPECT_THAT(e, HasSubstr("depth: cx = 4800 is invalid"));
  EXPECT_THAT(e, HasSubstr("inside the image"));
  e = camera(R"({"width": 480, "height": 270, "fx": 360, "fy": 3600, "cx": 240, "cy": 135})");
  EXPECT_THAT(e, HasSubstr("depth: fy = 3600 is invalid; fx and fy differ"));
  EXPECT_EQ(camera(R"({"width": 480, "height": 270, "fx": 360, "fy": 361, "cx": 240, "cy": 135})"),
            "");
}

// S7: a fault message holding \u0000 reached probes.csv and metrics.csv as a raw NUL byte.
TEST(HostileExports, ControlCharactersAreEscapedInEveryCsvField) {
  const std::string field = csvField(std::string("bad\0fault\x1b[31m,red", 18));
  EXPECT_EQ(field.find('\0'), std::string::npos);
  EXPECT_EQ(field.find('\x1b'), std::string::npos);
  EXPECT_EQ(field, "\"bad\\u0000fault\\u001b[31m,red\"");
  EXPECT_EQ(csvField("two\nlines"), "\"two\nlines\"");  // a newline stays, quoted (RFC 4180)
  EXPECT_EQ(printableText("tab\tok\x7f"), "tab\tok\\u007f");
}

// U7: max_grasps 0 said "[1, 100000] ... (0 or absent: no cap)" and -3 said "[0, 100000]".
TEST(HostileMethodParams, AMaxGraspsOfZeroOrBelowGetsOneRangeAndOneRemedy) {
  const auto error = [](const std::string& value) {
    return errorOf([&] {
      methodParamsFromJson(
          nlohmann::json::parse(R"({"selection": {"max_grasps": )" + value + "}}"));
    });
  };
  for (const char* v : {"0", "-3"}) {
    const std::string e = error(v);
    EXPECT_THAT(e, HasSubstr("must be a number in [1, 100000], got " + std::string(v)));
    EXPECT_THAT(e, HasSubstr("leave the key out for none"));
    EXPECT_THAT(e, Not(HasSubstr("0 or absent")));
  }
}

// U2, U3: a failed write left a 0-byte (or partial) file and gave no reason. /dev/full fails
// every write with ENOSPC: what a full disk does.
TEST_F(HostileInputs, AFailedWriteLeavesNoFileAndSaysWhy) {
  const std::string target = dir_ / "out.json";
  const std::string e = errorOf([&] {
    writeFileAtomically(target, [](const std::string& tmp) {
      std::ofstream(tmp) << "partial";
      throw Error("No space left on device");
    });
  });
  EXPECT_THAT(e, HasSubstr("cannot write '" + target + "': No space left on device"));
  EXPECT_FALSE(fs::exists(target));
  for (const auto& entry : fs::directory_iterator(dir_.path())) {
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr(".tmp."))) << "temporary left";
  }
  // The previous file stays whole when a new one cannot be written.
  writeTextAtomically(target, "{}\n");
  EXPECT_THROW(writeFileAtomically(target, [](const std::string&) { throw Error("full"); }), Error);
  std::ifstream in(target);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{}\n");
  // A folder under a file cannot be made; said before any work.
  write("file", "x");
  EXPECT_THAT(errorOf([&] { checkWritableFolder(dir_ / "file/sub", "output"); }),
              HasSubstr("is a file, not a folder"));
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
  checkWritableFolder(dir_ / "missing/sub", "output");  // fine, and creates nothing
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

// H1, T2, U1: the readers open only regular files, of a bounded size.
TEST_F(HostileInputs, OnlyRegularFilesOfBoundedSizeAreRead) {
  const std::string fifo = dir_ / "fifo.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(errorOf([&] { readJsonFile(fifo, "pool"); }), HasSubstr("is not a regular file"));
  EXPECT_THAT(errorOf([&] { readJsonFile(dir_.path(), "pool"); }), HasSubstr("is a directory"));
  EXPECT_THAT(errorOf([&] { readJsonFile("/dev/zero", "pool"); }),
              HasSubstr("is not a regular file"));
  const std::string big = write("big.json", "");
  ASSERT_EQ(::truncate(big.c_str(), 3 << 20), 0);  // sparse: no disk used
  EXPECT_THAT(errorOf([&] { readInputFile(big, "pose", 1 << 20); }),
              HasSubstr("holds 3.1 MB, more than the 1.0 MB"));
  const RegularFileRead head = readRegularFile(big, 4 << 20, 16);
  ASSERT_TRUE(head.bytes);
  EXPECT_EQ(head.bytes->size(), 16u);
  EXPECT_EQ(head.size, 3u << 20);
}

}  // namespace
}  // namespace palpate
