// Measures the motion codec's defaults on the corpus: for each setting of
// one parameter (the others at their defaults), the file size of every
// entry at 0.5 % KG, as a ratio to single-pass PCA measured in the same run.
//   build/bench/mpca_tune_motion [ENTRY...]   (Release build; minutes)
//   MPCA_TUNE_SETTINGS='overlap=0;overlap=0,min-part=0.05' build/bench/mpca_tune_motion
// The table it prints is kept in bench/results.md.
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "codec/enc/encoder.h"
#include "io/input.h"

using namespace mpca;

int main(int argc, char** argv) {
  const std::string corpus = MPCA_SHARED_CORPUS;
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) names.push_back(argv[i]);
  if (names.empty()) {
    std::ifstream in(corpus + "/manifest.json");
    if (!in) { std::fprintf(stderr, "no corpus at %s\n", corpus.c_str()); return 0; }
    const nlohmann::json manifest = nlohmann::json::parse(in);
    for (const auto& e : manifest["entries"]) names.push_back(e["name"]);
  }
  // A setting is "name=value[,name=value...]" over the options below.
  auto apply = [](EncodeOptions& o, const std::string& setting) {
    size_t at = 0;
    while (at < setting.size()) {
      size_t comma = setting.find(',', at);
      std::string item = setting.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
      at = comma == std::string::npos ? setting.size() : comma + 1;
      size_t eq = item.find('=');
      if (eq == std::string::npos) continue;
      const std::string key = item.substr(0, eq);
      const double v = std::atof(item.substr(eq + 1).c_str());
      if (key == "overlap") o.overlap = int(v);
      else if (key == "grow") o.motion.grow_threshold = v;
      else if (key == "merge") o.motion.merge_threshold = v;
      else if (key == "passes") o.passes = int(v);
      else if (key == "min-part") o.motion.min_part_fraction = v;
      else if (key == "split") o.motion.split_fraction = v;
      else if (key == "complexity") o.motion.complexity_threshold = v;
      else if (key == "part-align") o.part_alignment = v != 0;
    }
  };
  std::vector<std::string> settings = {"defaults", "overlap=0", "overlap=2", "grow=0.7", "grow=0.9", "passes=2",
                                       "min-part=0.05", "min-part=0.1", "complexity=0.003", "part-align=0"};
  if (const char* env = std::getenv("MPCA_TUNE_SETTINGS")) {  // ';'-separated
    settings.clear();
    std::string list = env;
    for (size_t at = 0; at < list.size();) {
      size_t semi = list.find(';', at);
      settings.push_back(list.substr(at, semi == std::string::npos ? std::string::npos : semi - at));
      at = semi == std::string::npos ? list.size() : semi + 1;
    }
  }
  std::printf("| setting |");
  for (const auto& n : names) std::printf(" %s |", n.c_str());
  std::printf(" geomean |\n|---|");
  for (size_t i = 0; i <= names.size(); ++i) std::printf("---|");
  std::printf("\n");
  std::map<std::string, Animation> inputs;
  std::map<std::string, double> pca_bytes;
  for (const auto& n : names) {
    inputs[n] = io::ReadAnimation(corpus + "/" + n + "/" + n + ".pc2", {});
    EncodeOptions o;
    o.method = Method::kPca;
    pca_bytes[n] = double(Encode(inputs[n], o).bytes.size());
  }
  for (const auto& s : settings) {
    std::printf("| %s |", s.c_str());
    double log_sum = 0;
    for (const auto& n : names) {
      EncodeOptions o;
      apply(o, s);
      // EncodeMotion alone: the ratio shows what the decomposition does,
      // before Encode's fallback to one part.
      const double ratio = double(EncodeMotion(inputs[n], o).bytes.size()) / pca_bytes[n];
      log_sum += std::log(ratio);
      std::printf(" %.3f |", ratio);
      std::fflush(stdout);
    }
    std::printf(" %.3f |\n", std::exp(log_sum / double(names.size())));
  }
}
