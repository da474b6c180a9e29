#include "tests/test_support.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "codec/dec/dec_memory.h"
#include "codec/dec/dec_model.h"
#include "codec/enc/decode_animation.h"
#include "corpus/generator.h"

namespace fs = std::filesystem;

namespace mpca::test {

std::string SharedCorpus() {
  std::error_code ec;
  return fs::exists(fs::path(MPCA_SHARED_CORPUS) / "manifest.json", ec) ? std::string(MPCA_SHARED_CORPUS) : "";
}

namespace {
struct TempRoot {
  fs::path path;
  TempRoot() {
    path = fs::temp_directory_path() / ("mpca-test-" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

std::string TempDir(const std::string& name) {
  static TempRoot root;
  fs::path p = root.path / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

Animation SmallCreature() { return corpus::GenerateCreature({8, 6, 20, 30.0}); }

Animation MediumCreature() { return corpus::GenerateCreature(corpus::DemoCreature()); }

std::vector<std::string> CorpusEntries() {
  std::vector<std::string> names;
  if (SharedCorpus().empty()) return names;
  std::ifstream in(fs::path(SharedCorpus()) / "manifest.json");
  nlohmann::json j = nlohmann::json::parse(in);
  for (const auto& e : j["entries"]) names.push_back(e["name"].get<std::string>());
  return names;
}

size_t VerticesNearerToAnother(const Animation& input, const float* decoded_frame, uint32_t frame) {
  const float* in = input.Frame(frame);
  auto distance2 = [](const float* p, const float* q) {
    const double x = double(p[0]) - q[0], y = double(p[1]) - q[1], z = double(p[2]) - q[2];
    return x * x + y * y + z * z;
  };
  size_t nearer = 0;
  for (uint32_t v = 0; v < input.vertex_count; ++v) {
    const float* d = decoded_frame + size_t(3) * v;
    const double own = distance2(d, in + size_t(3) * v);
    for (uint32_t u = 0; u < input.vertex_count; ++u)
      if (u != v && distance2(d, in + size_t(3) * u) < own) {
        ++nearer;
        break;
      }
  }
  return nearer;
}

mpca_status OpenWithWorkLimit(const std::vector<uint8_t>& file, uint64_t limit) {
  dec::OpenOptions options;
  options.max_mesh_prediction_work = limit;
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::Model model;
  const mpca_status s = dec::OpenModel(file.data(), file.size(), options, memory, &model);
  dec::FreeModel(memory, &model);
  return s;
}

void ExpectSameFrames(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  const Animation x = DecodeAnimation(a, "first"), y = DecodeAnimation(b, "second");
  ASSERT_EQ(x.positions.size(), y.positions.size());
  EXPECT_EQ(std::memcmp(x.positions.data(), y.positions.data(), x.positions.size() * sizeof(float)), 0);
}

}  // namespace mpca::test
