// mpca-gen: write the project's generated test animation as PC2 + OBJ.
#include <CLI/CLI.hpp>
#include <filesystem>

#include "corpus/generator.h"
#include "io/obj.h"
#include "io/pc2.h"
#include "tools/tool_common.h"

int main(int argc, char** argv) {
  using namespace mpca;
  CLI::App app{"mpca-gen: write the generated 'creature' test animation as OUT.pc2 and OUT.obj."};
  std::string output;
  corpus::CreatureOptions o;
  bool force = false;
  app.add_option("-o,--output", output, "output .pc2 (the topology goes to the .obj beside it)")->required();
  app.add_option("--rings", o.rings, "body rings (default 24)")->check(CLI::Range(2, 100000));
  app.add_option("--sides", o.sides, "vertices per ring (default 12)")->check(CLI::Range(3, 100000));
  app.add_option("--frames", o.frames, "frames (default 60)")->check(CLI::Range(1, 1000000));
  app.add_flag("-f,--force", force, "overwrite existing files");
  CLI11_PARSE(app, argc, argv);
  return tools::RunTool("mpca-gen", [&] {
    const std::string obj = std::filesystem::path(output).replace_extension(".obj").string();
    tools::CheckOutputPath(output, "", force);
    tools::CheckOutputPath(obj, "", force);
    Animation a = corpus::GenerateCreature(o);
    io::WritePc2(output, a);
    io::WriteObjFrame(obj, a, 0);
    return 0;
  });
}
