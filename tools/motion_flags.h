// The motion-analysis thresholds as command-line options, shared by
// mpca-enc and mpca-seg so both spell and document them alike.
#pragma once
#include <CLI/CLI.hpp>

#include "codec/enc/enc_motion_analysis.h"

namespace mpca::tools {

inline void AddMotionFlags(CLI::App& app, enc::MotionOptions& o, const char* min_part_help) {
  app.add_option("--complexity-threshold", o.complexity_threshold,
                 "delta_c: eigenvector motion range counted as needed, fraction of the bbox diagonal (default 0.01)");
  app.add_option("--correlation-threshold", o.correlation_threshold, "lambda_c of Eq. 4 (default 0.9)");
  app.add_option("--epsilon", o.epsilon, "epsilon of Eq. 5 (default 0.5)");
  app.add_option("--grow-threshold", o.grow_threshold, "similarity to join a growing part (default 0.8)");
  app.add_option("--grow-quantile", o.grow_quantile,
                 "instead of --grow-threshold: the threshold is this quantile of each analysed subset's own edge "
                 "similarities, e.g. 0.3 (mpca-seg: 0.3 unless --grow-threshold is given; mpca-enc tries 0.3 and 0.5 by rate)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--merge-threshold", o.merge_threshold, "similarity to merge a fragment into a neighbour (default 0.5)");
  app.add_option("--min-part", o.min_part_fraction, min_part_help);
  app.add_option("--split-fraction", o.split_fraction, "third pass splits parts over this share of the vertices (default 0.3)");
}

}  // namespace mpca::tools
