#include "impactfit/fit/features.h"

namespace impactfit::fit {

const char* ToString(Quality q) {
  switch (q) {
    case Quality::kGood:
      return "good";
    case Quality::kDoubtful:
      return "doubtful";
    case Quality::kMissing:
      return "missing";
  }
  return "missing";
}

}  // namespace impactfit::fit
