// The whole per-case feature chain for one record: ExtractFeatures
// (features_extract.h) for every feature but c1 and c2, then the Eq. 7 fit of
// c1 and c2 (decay_fit.h) holding the measured T, t_p, h_res*, b and f_res.
// When a quantity the Eq. 7 fit holds is missing (e.g. no h(t) channel, so no
// h_res* or b), c1 and c2 are left Missing with the reason.
#pragma once

#include "impactfit/fit/decay_fit.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/features_extract.h"

namespace impactfit::fit {

CaseFeatures ExtractCaseFeatures(const ImpactRecord& record,
                                 const FeatureExtractionOptions& options = {},
                                 const DecayFitOptions& decay = {});

}  // namespace impactfit::fit
