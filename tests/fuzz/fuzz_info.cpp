// mpca-info's parser: walks chunks past bad CRCs, parses metadata, decodes,
// and formats the report (JSON with invalid UTF-8 replaced, and text).
#include "codec/common/animation.h"
#include "tools/file_report.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const nlohmann::json j = mpca::tools::DescribeFile(std::vector<uint8_t>(data, data + size), "fuzz");
    (void)j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace);
    (void)mpca::tools::FormatDescription(j);
  } catch (const mpca::Error&) {
    // not an mpca file: refused with a message, as the tool does
  }
  return 0;
}
