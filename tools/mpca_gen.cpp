// mpca-gen: write one of the project's generated test animations as PC2 + OBJ.
#include <CLI/CLI.hpp>
#include <filesystem>

#include "corpus/families.h"
#include "corpus/generator.h"
#include "io/obj.h"
#include "io/pc2.h"
#include "tools/tool_common.h"

int main(int argc, char** argv) {
  using namespace mpca;
  CLI::App app{"mpca-gen: write a generated test animation as OUT.pc2 and OUT.obj."};
  std::string output, kind = "creature";
  corpus::CreatureOptions o;
  uint32_t resolution = 24;
  bool force = false;
  std::string up = "y";
  std::string kinds = "creature";
  for (corpus::Family f : corpus::AllFamilies()) kinds += ", " + corpus::FamilyName(f);
  app.add_option("-o,--output", output, "output .pc2 (the topology goes to the .obj beside it)")->required();
  app.add_option("--kind", kind, "what to generate: " + kinds + " (default creature)");
  app.add_option("--resolution", resolution, "other kinds: grid side or sphere rings (default 24)")
      ->check(CLI::Range(4, 4096));
  app.add_option("--rings", o.rings, "creature: body rings (default 24)")->check(CLI::Range(2, 100000));
  app.add_option("--sides", o.sides, "creature: vertices per ring (default 12)")->check(CLI::Range(3, 100000));
  app.add_option("--frames", o.frames, "frames (default 60)")->check(CLI::Range(1, 1000000));
  app.add_option("--up", up, "the generated model's up axis: y (as generated) or z (turned +90 degrees about x, as Blender writes)")
      ->check(CLI::IsMember({"y", "z"}));
  app.add_flag("-f,--force", force, "overwrite existing files");
  CLI11_PARSE(app, argc, argv);
  return tools::RunTool("mpca-gen", [&] {
    const std::string obj = std::filesystem::path(output).replace_extension(".obj").string();
    if (kind != "creature") corpus::FamilyFromName(kind);  // an unknown kind fails before any file is touched
    tools::CheckOutputPath(output, "", force);
    tools::CheckOutputPath(obj, "", force);
    Animation a = kind == "creature"
                      ? corpus::GenerateCreature(o)
                      : corpus::GenerateFamily(corpus::FamilyFromName(kind), {resolution, o.frames, o.fps});
    if (up == "z")
      for (size_t i = 0; i + 2 < a.positions.size(); i += 3) {
        const float y = a.positions[i + 1], z = a.positions[i + 2];
        a.positions[i + 1] = -z;
        a.positions[i + 2] = y;
      }
    io::WritePc2(output, a);
    io::WriteObjFrame(obj, a, 0);
    return 0;
  });
}
