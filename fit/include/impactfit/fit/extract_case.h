// The whole per-case feature chain for one record: ExtractFeatures
// (features_extract.h) for the signal features (f_res, h_res*, k_res*, the
// growth rate of h(t), the first peak, the impulse, a first T from the
// post-peak window), then the per-case model fit (decay_fit.h, FitCaseModel)
// that defines T, u_r, the phase t_p* (hence the c_n sample) and c1, c2 as
// the parameters of the loading function's own terms. b = beta T is then
// expressed with the model's T (b = beta t_bar instead where the options'
// contact_height_shape is kPerTBar: the same h(t), b per unit t_bar). When a quantity the model fit holds is
// missing (e.g. no h(t) channel, so no h_res* or growth rate), T stays the
// window fit's and the phase, c1 and c2 are left Missing with the reason.
#pragma once

#include "impactfit/fit/coefficients.h"
#include "impactfit/fit/decay_fit.h"
#include "impactfit/fit/features.h"
#include "impactfit/fit/features_extract.h"

namespace impactfit::fit {

// `law_start` (optional): a coefficient set whose law values at the case
// start the model fit (c1, c2; and T where the window fit found none).
CaseFeatures ExtractCaseFeatures(const ImpactRecord& record,
                                 const FeatureExtractionOptions& options = {},
                                 const CaseModelFitOptions& model = {},
                                 const CoefficientSet* law_start = nullptr);

}  // namespace impactfit::fit
