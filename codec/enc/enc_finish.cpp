#include "codec/enc/enc_finish.h"

#include <algorithm>
#include <stdexcept>

#include "codec/enc/enc_parallel.h"
#include "codec/enc/enc_self_check.h"
#include "codec/enc/enc_target.h"

namespace mpca::enc {

Unfinished WithEveryTool(EncodeResult attempt, StreamContents contents, const EncodeOptions& o) {
  Unfinished u;
  const bool same = contents.zstd_level == FastLevel(o) && contents.map_references == o.map_references &&
                    contents.table_references == o.table_references && contents.twins == o.twins;
  contents.zstd_level = FastLevel(o);
  contents.map_references = o.map_references;
  contents.table_references = o.table_references;
  contents.twins = o.twins;
  u.result = std::move(attempt);
  if (!same && !u.result.bytes.empty()) u.result.bytes = WriteStream(contents);
  u.contents = std::move(contents);
  return u;
}

EncodeResult FinishBest(std::vector<Unfinished> candidates, const EncodeOptions& o) {
  if (candidates.empty()) throw std::logic_error("no candidate file to finish");
  size_t best = 0;
  for (size_t i = 1; i < candidates.size(); ++i)
    if (BetterResult(candidates[i].result, candidates[best].result)) best = i;
  // Which candidates are written again: the best, and those that met the
  // target as it did within kFinishMargin of its size.
  const bool lead_met = candidates[best].result.target_met;
  const double lead_bytes = double(candidates[best].result.bytes.size());
  // (Of files that miss, the one nearest the target is kept whatever its
  // size: only it is written again.)
  std::vector<size_t> finished;
  for (size_t i = 0; i < candidates.size(); ++i)
    if (i == best || (lead_met && candidates[i].result.target_met &&
                      double(candidates[i].result.bytes.size()) <= kFinishMargin * lead_bytes))
      finished.push_back(i);
  // Each is written at the final level, and where its arrays may reuse
  // tables, once more with its width-8 arrays kept (StreamContents::
  // keep_width8); the writes are independent, so they share the cores.
  struct Write {
    size_t candidate;
    bool keep_width8;
    std::vector<uint8_t> bytes;
  };
  std::vector<Write> writes;
  for (size_t i : finished) {
    if (candidates[i].contents.zstd_level == o.zstd_level) continue;  // already final
    writes.push_back({i, false, {}});
    if (candidates[i].contents.rans && candidates[i].contents.table_references) writes.push_back({i, true, {}});
  }
  if (!writes.empty() && o.progress) o.progress("compressing at zstd level " + std::to_string(o.zstd_level));
  ParallelFor(writes.size(), o.threads, [&](size_t w) {
    StreamContents contents = candidates[writes[w].candidate].contents;
    contents.zstd_level = o.zstd_level;
    contents.keep_width8 = writes[w].keep_width8;
    writes[w].bytes = WriteStream(contents);
  });
  // A final write replaces the candidate's bytes only where smaller: the
  // level is not recorded in the file, so the fast level's bytes stand
  // where no slower write beat them, and a slower level is never larger.
  for (Write& w : writes) {
    Unfinished& c = candidates[w.candidate];
    if (w.bytes.size() < c.result.bytes.size()) c.result.bytes = std::move(w.bytes);
  }
  // The best final file, ties to the earlier candidate.
  EncodeResult kept;
  for (size_t i : finished)
    if (kept.bytes.empty() || BetterResult(candidates[i].result, kept)) kept = std::move(candidates[i].result);
  // The attempts' self-checks decoded their own files, not these: the
  // frames are the same (the tools and the zstd level change no value), so
  // what is left to check is that the file opens. One the encoder cannot
  // read back is its own bug, refused here rather than written.
  if (!FileOpens(kept.bytes)) throw std::logic_error("the final file does not open");
  return kept;
}

}  // namespace mpca::enc
