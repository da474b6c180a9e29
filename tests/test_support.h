// Helpers shared by the test programs.
#pragma once
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::test {

// ../shared/corpus, or "" when absent (tests then GTEST_SKIP with a message).
std::string SharedCorpus();

// A fresh empty directory under the system temp folder, removed at exit.
std::string TempDir(const std::string& name);

// The small generated animation used by format and golden tests (one
// part pays there: it codes as version 1.0).
Animation SmallCreature();
// The demo's creature, large enough for parts to pay (version 2.0).
Animation MediumCreature();

// Names of the corpus entries in manifest.json (empty without the corpus).
std::vector<std::string> CorpusEntries();

}  // namespace mpca::test

#define MPCA_REQUIRE_CORPUS()                                                        \
  do {                                                                               \
    if (mpca::test::SharedCorpus().empty())                                          \
      GTEST_SKIP() << "../shared/corpus is absent: corpus test skipped";             \
  } while (0)
