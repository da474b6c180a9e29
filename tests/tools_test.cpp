// The command-line tools as a user runs them: exit codes, one-line errors,
// no partial outputs, inputs never overwritten.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "codec/enc/encoder.h"
#include "io/file_util.h"
#include "io/pc2.h"
#include "io/obj.h"
#include "tests/test_support.h"
#include "tools/file_report.h"

namespace fs = std::filesystem;
using namespace mpca;

namespace {

struct ToolRun {
  int exit_code;
  std::string out, err;
};

ToolRun Tool(const std::string& args) {
  const std::string dir = test::TempDir("capture");
  const std::string cmd = std::string(MPCA_TOOLS_DIR) + "/" + args + " >" + dir + "/out 2>" + dir + "/err";
  int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir + "/out"), slurp(dir + "/err")};
}

size_t Lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

// A generated PC2 + OBJ pair in a fresh folder.
std::string Sample(const std::string& name) {
  const std::string dir = test::TempDir(name);
  Animation a = test::SmallCreature();
  io::WritePc2(dir + "/c.pc2", a);
  io::WriteObjFrame(dir + "/c.obj", a, 0);
  return dir;
}

}  // namespace

TEST(Tools, EncodeDecodeInfoRoundTrip) {
  const std::string dir = Sample("roundtrip");
  ToolRun enc = Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/c.mpca --json");
  ASSERT_EQ(enc.exit_code, 0) << enc.err;
  nlohmann::json j = nlohmann::json::parse(enc.out);
  for (const char* key : {"vertices", "frames", "bytes", "ratio_to_float32", "bpvf", "kg_percent", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_LE(j["kg_percent"].get<double>(), 0.5);
  EXPECT_EQ(j["bytes"].get<size_t>(), fs::file_size(dir + "/c.mpca"));

  ToolRun dec = Tool("mpca-dec " + dir + "/c.mpca -o " + dir + "/d.pc2");
  ASSERT_EQ(dec.exit_code, 0) << dec.err;
  Animation d = io::ReadPc2(dir + "/d.pc2");
  EXPECT_EQ(d.frame_count, test::SmallCreature().frame_count);
  EXPECT_EQ(io::ReadObj(dir + "/d.obj").vertex_count(), d.vertex_count);

  ToolRun range = Tool("mpca-dec " + dir + "/c.mpca -o " + dir + "/frames --frames 2:5");
  ASSERT_EQ(range.exit_code, 0) << range.err;
  EXPECT_TRUE(fs::exists(dir + "/frames/0002.obj"));
  EXPECT_TRUE(fs::exists(dir + "/frames/0004.obj"));
  EXPECT_FALSE(fs::exists(dir + "/frames/0005.obj"));
  EXPECT_FALSE(fs::exists(dir + "/frames/0001.obj"));

  ToolRun info = Tool("mpca-info " + dir + "/c.mpca --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  nlohmann::json i = nlohmann::json::parse(info.out);
  EXPECT_TRUE(i["valid"].get<bool>());
  EXPECT_EQ(i["vertices"].get<uint32_t>(), d.vertex_count);
  EXPECT_EQ(i["chunks"].front()["type"], "HEAD");
  EXPECT_EQ(i["chunks"].back()["type"], "MEND");
  ToolRun text = Tool("mpca-info " + dir + "/c.mpca");
  EXPECT_NE(text.out.find("BASE"), std::string::npos);
}

TEST(Tools, DecodeToGlbReportsItsErrorAndRefusesMisuse) {
  const std::string dir = Sample("glb");
  ASSERT_EQ(Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/c.mpca -q").exit_code, 0);
  ToolRun glb = Tool("mpca-dec " + dir + "/c.mpca -o " + dir + "/c.glb");
  ASSERT_EQ(glb.exit_code, 0) << glb.err;
  EXPECT_NE(glb.out.find("of the bbox diagonal at frames"), std::string::npos) << glb.out;
  std::vector<uint8_t> head = io::ReadFileBytes(dir + "/c.glb");
  ASSERT_GT(head.size(), 12u);
  EXPECT_EQ(std::string(head.begin(), head.begin() + 4), "glTF");
  EXPECT_NE(Tool("mpca-dec " + dir + "/c.mpca -o " + dir + "/c.glb").exit_code, 0);  // exists, no -f
  ToolRun frames = Tool("mpca-dec " + dir + "/c.mpca -o " + dir + "/d.glb --frames 1:3");
  EXPECT_NE(frames.exit_code, 0);
  EXPECT_EQ(Lines(frames.err), 1u) << frames.err;
  EXPECT_FALSE(fs::exists(dir + "/d.glb"));
  ToolRun quantize = Tool("mpca-dec " + dir + "/c.mpca -o " + dir + "/d.pc2 --quantize");
  EXPECT_NE(quantize.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir + "/d.pc2"));
}

TEST(Tools, InfoPrintsNoControlBytesFromTheFile) {
  EncodeOptions o;
  o.method = Method::kPca;
  o.source_name = "clip\x1b]0;owned\x07\x1b[2J\xff.pc2";  // terminal escapes, not UTF-8
  const std::vector<uint8_t> bytes = Encode(test::SmallCreature(), o).bytes;
  const std::string text = tools::FormatDescription(tools::DescribeFile(bytes, "x.mpca"));
  EXPECT_NE(text.find("clip?]0;owned??[2J"), std::string::npos) << text;
  for (char c : text) EXPECT_TRUE(c == '\n' || static_cast<unsigned char>(c) >= 0x20) << int(c);
  const std::string dir = test::TempDir("info-escape");
  io::WriteFileAtomically(dir + "/x.mpca", bytes);
  ToolRun json = Tool("mpca-info " + dir + "/x.mpca --json");
  EXPECT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json parsed = nlohmann::json::parse(json.out);  // valid JSON despite the \xff
  EXPECT_TRUE(parsed["metadata"].contains("source"));
}

TEST(Tools, BadInputGivesOneLineAndNoOutput) {
  const std::string dir = Sample("bad");
  ToolRun missing = Tool("mpca-enc " + dir + "/nope.pc2 -o " + dir + "/x.mpca");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_EQ(Lines(missing.err), 1u) << missing.err;
  EXPECT_NE(missing.err.find("nope.pc2"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/x.mpca"));

  // A corrupt .mpca: mpca-dec refuses it and writes nothing.
  ASSERT_EQ(Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/c.mpca -q").exit_code, 0);
  std::vector<uint8_t> bytes = io::ReadFileBytes(dir + "/c.mpca");
  bytes[bytes.size() / 2] ^= 0xFF;
  io::WriteFileAtomically(dir + "/bad.mpca", bytes);
  ToolRun dec = Tool("mpca-dec " + dir + "/bad.mpca -o " + dir + "/out.pc2");
  EXPECT_NE(dec.exit_code, 0);
  EXPECT_EQ(Lines(dec.err), 1u) << dec.err;
  EXPECT_NE(dec.err.find("crc"), std::string::npos) << dec.err;
  EXPECT_FALSE(fs::exists(dir + "/out.pc2"));
  EXPECT_NE(Tool("mpca-info " + dir + "/bad.mpca").exit_code, 0);

  // NaN coordinates are named.
  Animation a = test::SmallCreature();
  a.positions[5] = std::nanf("");
  io::WritePc2(dir + "/nan.pc2", a);
  io::WriteObjFrame(dir + "/nan.obj", test::SmallCreature(), 0);
  ToolRun nan = Tool("mpca-enc " + dir + "/nan.pc2 -o " + dir + "/nan.mpca");
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_NE(nan.err.find("non-finite"), std::string::npos) << nan.err;
  EXPECT_FALSE(fs::exists(dir + "/nan.mpca"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
}

TEST(Tools, InputsAreNeverOverwritten) {
  const std::string dir = Sample("overwrite");
  const auto before = io::ReadFileBytes(dir + "/c.pc2");
  ToolRun same = Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/c.pc2 -f");
  EXPECT_NE(same.exit_code, 0);
  EXPECT_EQ(io::ReadFileBytes(dir + "/c.pc2"), before);
  ASSERT_EQ(Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/c.mpca -q").exit_code, 0);
  ToolRun exists = Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/c.mpca");
  EXPECT_NE(exists.exit_code, 0);
  EXPECT_NE(exists.err.find("-f"), std::string::npos) << exists.err;
}

TEST(Tools, HelpIsAvailable) {
  for (const char* tool : {"mpca-enc", "mpca-dec", "mpca-info", "mpca-gen", "mpca-seg", "mpca-rd"}) {
    ToolRun r = Tool(std::string(tool) + " --help");
    EXPECT_EQ(r.exit_code, 0) << tool;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << tool;
  }
}

TEST(Tools, DemoRunsWithoutInput) {
  const std::string dir = test::TempDir("demo");
  ToolRun r = Tool("mpca-enc --demo -o " + dir + "/demo.mpca");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("bpvf"), std::string::npos);
  EXPECT_NE(r.out.find("KG error"), std::string::npos);
}

TEST(Tools, SegWritesPartsMeshesAndPictures) {
  const std::string dir = test::TempDir("seg");
  Animation a = test::MediumCreature();
  io::WritePc2(dir + "/c.pc2", a);
  io::WriteObjFrame(dir + "/c.obj", a, 0);
  // Ground truth: the body is one part, the ball another (unused vertex with the body).
  std::string labels;
  for (uint32_t v = 0; v < a.vertex_count; ++v) labels += (v >= 48 * 16 && v + 1 < a.vertex_count ? "1\n" : "0\n");
  std::ofstream(dir + "/c.labels") << labels;
  ToolRun r = Tool("mpca-seg " + dir + "/c.pc2 -o " + dir + "/out --json --size 128 --labels " + dir + "/c.labels");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["parts"].get<uint32_t>(), 2u);
  EXPECT_GT(j["nmi"].get<double>(), 0.1);  // mpca-seg splits the body further: NMI against two labels is low
  std::ifstream ids(dir + "/out/parts.txt");
  std::vector<uint32_t> part;
  for (uint32_t p; ids >> p;) part.push_back(p);
  ASSERT_EQ(part.size(), a.vertex_count);  // one id per input vertex, in input order
  // No part holds both body and ball (the unused vertex aside).
  std::map<uint32_t, std::set<bool>> kinds;
  for (uint32_t v = 0; v + 1 < a.vertex_count; ++v) kinds[part[v]].insert(v >= 48 * 16);
  for (const auto& [p, k] : kinds) EXPECT_EQ(k.size(), 1u) << "part " << p << " mixes body and ball";
  for (const char* png : {"parts-front.png", "parts-side.png", "complexity.png", "similarity.png"}) {
    std::vector<uint8_t> bytes = io::ReadFileBytes(dir + "/out/" + png);
    ASSERT_GT(bytes.size(), 8u) << png;
    EXPECT_EQ(0, std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8)) << png;
  }
  std::vector<uint8_t> glb = io::ReadFileBytes(dir + "/out/parts.glb");
  ASSERT_GT(glb.size(), 20u);
  EXPECT_EQ(0, std::memcmp(glb.data(), "glTF", 4));
  EXPECT_NE(std::string(glb.begin(), glb.end()).find("COLOR_0"), std::string::npos);
  std::vector<uint8_t> ply = io::ReadFileBytes(dir + "/out/parts.ply");
  EXPECT_NE(std::string(ply.begin(), ply.end()).find("element vertex " + std::to_string(a.vertex_count)), std::string::npos);
}

TEST(Tools, RdWritesCsvPlotAndSummaryAndResumes) {
  const std::string dir = Sample("rd");
  const std::string cmd = "mpca-rd " + dir + "/c.pc2 -o " + dir + "/rd -q --methods pca pca-affine motion float32-zstd gltf-quantized16 iframe-pframe draco-per-frame --targets 1 0.5";
  ToolRun first = Tool(cmd);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  auto lines = [&] {
    std::ifstream in(dir + "/rd/rd.csv");
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  };
  std::vector<std::string> rows = lines();
  // header, pca x2, pca-affine x2, motion x2, lossless, q16, then 5 widths each for I+P frames and Draco
  ASSERT_EQ(rows.size(), 1u + 2 + 2 + 2 + 1 + 1 + 5 + 5);
  EXPECT_EQ(rows[0].rfind("input,method,target,bytes,bpvf,bpvf_without_connectivity,kg_percent", 0), 0u);
  EXPECT_NE(rows[1].find("c,pca,1,"), std::string::npos);
  std::string svg;
  {
    std::ifstream in(dir + "/rd/rd.svg");
    svg.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("bpvf"), std::string::npos);
  EXPECT_NE(svg.find("draco-per-frame"), std::string::npos);  // legend
  std::vector<uint8_t> png = io::ReadFileBytes(dir + "/rd/rd.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(0, std::memcmp(png.data(), "\x89PNG\r\n\x1a\n", 8));
  std::string md;
  {
    std::ifstream in(dir + "/rd/summary.md");
    md.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_NE(md.find("| c | pca |"), std::string::npos);
  // A second run measures nothing again; a new target adds only its rows.
  ASSERT_EQ(Tool(cmd).exit_code, 0);
  EXPECT_EQ(lines(), rows);
  ASSERT_EQ(Tool(cmd + " 0.2").exit_code, 0);
  EXPECT_EQ(lines().size(), rows.size() + 3);
  // Every mpca row says whether its target was met, checked here against
  // the row's own measured error; baselines have no target.
  for (size_t i = 1; i < lines().size(); ++i) {
    std::vector<std::string> f;
    std::stringstream row(lines()[i]);
    for (std::string x; std::getline(row, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 12u) << lines()[i];
    if (f[1] == "pca" || f[1] == "pca-affine" || f[1] == "motion")
      EXPECT_EQ(f[10], std::stod(f[6]) <= std::stod(f[2]) ? "1" : "0") << lines()[i];
    else
      EXPECT_EQ(f[10], "-") << lines()[i];
    EXPECT_EQ(f[11].rfind("mpca ", 0), 0u) << lines()[i];
  }
  // Rows of another encoder version are not mixed with new ones, nor
  // silently dropped: the run refuses and the old table is kept.
  std::vector<std::string> old = lines();
  std::string forged = old[0] + "\n";
  std::string first_row = old[1];
  forged += first_row.substr(0, first_row.rfind(',')) + ",mpca 0.0.1\n";
  io::WriteFileAtomically(dir + "/rd/rd.csv", std::vector<uint8_t>(forged.begin(), forged.end()));
  ToolRun mixed = Tool(cmd);
  EXPECT_NE(mixed.exit_code, 0);
  EXPECT_NE(mixed.err.find("move it away"), std::string::npos) << mixed.err;
  EXPECT_EQ(lines().size(), 2u);
}

// A target the encoder cannot meet (one basis forced, a tight target) is a
// failure with one line and no file, even with -q; --best-effort writes the
// file and warns. A silently missed target is the worst outcome.
TEST(Tools, MissedTargetFailsUnlessBestEffort) {
  const std::string dir = Sample("miss");
  const std::string args = "mpca-enc " + dir + "/c.pc2 -o " + dir + "/m.mpca --bases 1 --target-error 0.01";
  ToolRun miss = Tool(args + " -q");
  EXPECT_NE(miss.exit_code, 0);
  EXPECT_EQ(Lines(miss.err), 1u) << miss.err;
  EXPECT_NE(miss.err.find("target"), std::string::npos) << miss.err;
  EXPECT_FALSE(fs::exists(dir + "/m.mpca"));
  ToolRun effort = Tool(args + " -q --best-effort");
  EXPECT_EQ(effort.exit_code, 0) << effort.err;
  EXPECT_NE(effort.err.find("warning"), std::string::npos) << effort.err;
  EXPECT_TRUE(fs::exists(dir + "/m.mpca"));
}

// --align chooses the maps; none and affine give files whose header says so.
TEST(Tools, AlignOptionIsHonoured) {
  const std::string dir = Sample("align");
  for (const std::string mode : {"none", "affine", "similarity", "auto"}) {
    ToolRun r = Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/" + mode + ".mpca --method pca --json --align " + mode);
    ASSERT_EQ(r.exit_code, 0) << mode << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["target_met"].get<bool>()) << mode;
    if (mode == "none") EXPECT_FALSE(j["aligned"].get<bool>());
    if (mode == "affine" || mode == "similarity") EXPECT_TRUE(j["aligned"].get<bool>()) << mode;
    ToolRun info = Tool("mpca-info " + dir + "/" + mode + ".mpca --json");
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const auto i = nlohmann::json::parse(info.out);
    // A similarity for the whole mesh is one part with its own maps (2.0).
    EXPECT_EQ(i.dump().find("\"PALN\"") != std::string::npos, mode == "similarity") << i.dump();
  }
  // The motion encoder under --align none writes no maps at all, global or
  // per part; under auto its metadata says what was chosen.
  const std::string medium = test::TempDir("align-medium");
  Animation creature = test::MediumCreature();
  io::WritePc2(medium + "/m.pc2", creature);
  io::WriteObjFrame(medium + "/m.obj", creature, 0);
  for (const std::string mode : {"none", "auto"}) {
    ToolRun r = Tool("mpca-enc " + medium + "/m.pc2 -o " + medium + "/" + mode + ".mpca -q --align " + mode);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto i = nlohmann::json::parse(Tool("mpca-info " + medium + "/" + mode + ".mpca --json").out);
    const std::string dump = i.dump();
    if (mode == "none") {
      EXPECT_EQ(dump.find("\"PALN\""), std::string::npos) << dump;
      EXPECT_EQ(dump.find("\"ALGN\""), std::string::npos) << dump;
    }
    EXPECT_TRUE(i["metadata"].contains("decomposition")) << dump;
    EXPECT_TRUE(i["metadata"].contains("alignment")) << dump;
  }
  // A threshold set by hand is used as given: no quantile search.
  ToolRun hand = Tool("mpca-enc " + medium + "/m.pc2 -o " + medium + "/hand.mpca -q --method motion --grow-threshold 0.7");
  ASSERT_EQ(hand.exit_code, 0) << hand.err;
  const auto h = nlohmann::json::parse(Tool("mpca-info " + medium + "/hand.mpca --json").out);
  ASSERT_TRUE(h["metadata"].contains("decomposition")) << h.dump();
  EXPECT_NE(h["metadata"]["decomposition"].get<std::string>().find("threshold 0.7,"), std::string::npos) << h.dump();
  ToolRun bad = Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/x.mpca --align sideways");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir + "/x.mpca"));
  ToolRun contradiction = Tool("mpca-enc " + dir + "/c.pc2 -o " + dir + "/x.mpca --no-align --align affine");
  EXPECT_NE(contradiction.exit_code, 0);
  EXPECT_EQ(Lines(contradiction.err), 1u) << contradiction.err;
}

// A PC2 cache coded in windows is read a window at a time; the file is the
// one the library writes from the whole sequence in memory, and mpca-info
// names its windows. glTF export of it is refused by name.
TEST(Tools, WindowedEncodeReadsThePc2InWindowsWithTheSameBytes) {
  const std::string dir = test::TempDir("windows");
  Animation creature = test::MediumCreature();  // 120 frames
  io::WritePc2(dir + "/m.pc2", creature);
  io::WriteObjFrame(dir + "/m.obj", creature, 0);
  ToolRun r = Tool("mpca-enc " + dir + "/m.pc2 -o " + dir + "/w.mpca --window 40 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["target_met"].get<bool>());
  EncodeOptions o;
  o.window = 40;
  o.source_name = "m.pc2";
  creature.source = dir + "/m.pc2";
  EXPECT_EQ(io::ReadFileBytes(dir + "/w.mpca"), Encode(creature, o).bytes);
  const auto info = nlohmann::json::parse(Tool("mpca-info " + dir + "/w.mpca --json").out);
  EXPECT_EQ(info["windows"].get<uint32_t>(), 3u) << info.dump();
  EXPECT_EQ(info["method"].get<std::string>(), "time windows");
  ToolRun glb = Tool("mpca-dec " + dir + "/w.mpca -o " + dir + "/w.glb");
  EXPECT_NE(glb.exit_code, 0);
  EXPECT_NE(glb.err.find("time-windowed"), std::string::npos) << glb.err;
  EXPECT_FALSE(fs::exists(dir + "/w.glb"));
}

// Memory follows the window, not the sequence: the same mesh for ten times
// the frames, coded in the same windows, peaks within 1.3x (each mpca-enc
// is its own child process, measured by wait4). One thread: with two, the
// peak depends on whether both threads' transients happen to coincide, and
// forty windows see that more often than four.
TEST(Tools, WindowedEncodeMemoryDoesNotGrowWithTheSequence) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's quarantine holds freed memory: peak RSS is not the program's";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  GTEST_SKIP() << "AddressSanitizer's quarantine holds freed memory: peak RSS is not the program's";
#endif
#endif
  const std::string dir = test::TempDir("long");
  long peak_kib[2];
  for (int i = 0; i < 2; ++i) {
    const std::string frames = i == 0 ? "400" : "4000";
    ASSERT_EQ(Tool("mpca-gen --kind biped --resolution 16 --frames " + frames + " -o " + dir + "/b" + frames + ".pc2")
                  .exit_code, 0);
    const std::string cmd = std::string(MPCA_TOOLS_DIR) + "/mpca-enc " + dir + "/b" + frames + ".pc2 -o " + dir +
                            "/b" + frames + ".mpca -q --window 100 --threads 1";
    const pid_t child = fork();
    if (child == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    struct rusage usage {};
    ASSERT_EQ(wait4(child, &status, 0, &usage), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
    peak_kib[i] = usage.ru_maxrss;
  }
  std::printf("[ memory ] 400 frames: %ld KiB, 4000 frames: %ld KiB peak (windows of 100)\n", peak_kib[0], peak_kib[1]);
  EXPECT_LE(double(peak_kib[1]), 1.3 * double(peak_kib[0]));
}
