// mpca-info: what is inside an .mpca file: header, chunk table with sizes
// and CRC state, metadata, and whether the whole file decodes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>

#include "codec/common/animation.h"
#include "io/file_util.h"
#include "tools/file_report.h"
#include "tools/tool_common.h"

int main(int argc, char** argv) {
  using namespace mpca;
  CLI::App app{"mpca-info: print the header, chunk table (sizes, CRC state) and metadata of an .mpca file."};
  std::string input;
  bool json = false;
  app.add_option("input", input, "input .mpca file")->required();
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  return tools::RunTool("mpca-info", [&] {
    std::vector<uint8_t> bytes = io::ReadFileBytes(input);
    const nlohmann::json j = tools::DescribeFile(bytes, input);
    if (json)
      // Metadata comes from the file: bytes that are not UTF-8 print as U+FFFD.
      std::printf("%s\n", j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    else
      std::fputs(tools::FormatDescription(j).c_str(), stdout);
    return j["valid"].get<bool>() ? 0 : 1;
  });
}
