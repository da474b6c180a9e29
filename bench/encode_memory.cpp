// Peak resident memory (VmHWM) and time of encoding each corpus entry with
// each method, each encode in its own child process.
//   build/bench/mpca_encode_memory [ENTRY...]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "codec/enc/encoder.h"
#include "io/input.h"

using namespace mpca;

int main(int argc, char** argv) {
  const std::string corpus = MPCA_SHARED_CORPUS;
  std::vector<std::string> names(argv + 1, argv + argc);
  if (names.empty()) {
    std::ifstream in(corpus + "/manifest.json");
    if (!in) { std::fprintf(stderr, "no corpus at %s\n", corpus.c_str()); return 0; }
    const nlohmann::json manifest = nlohmann::json::parse(in);
    for (const auto& e : manifest["entries"]) names.push_back(e["name"]);
  }
  std::printf("| entry | method | encode s | peak RSS MiB |\n|---|---|---|---|\n");
  for (const auto& name : names)
    for (Method method : {Method::kPca, Method::kMotion}) {
      const auto start = std::chrono::steady_clock::now();
      pid_t child = fork();
      if (child == 0) {
        Animation a = io::ReadAnimation(corpus + "/" + name + "/" + name + ".pc2", {});
        EncodeOptions o;
        o.method = method;
        Encode(a, o);
        _exit(0);
      }
      int status = 0;
      rusage usage{};
      wait4(child, &status, 0, &usage);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf("| %s | %s | %.2f | %.1f |\n", name.c_str(), method == Method::kPca ? "pca" : "motion", seconds,
                  usage.ru_maxrss / 1024.0);
      std::fflush(stdout);
    }
}
