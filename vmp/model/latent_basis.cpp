// SPDX-License-Identifier: MIT
#include "vmp/model/latent_basis.h"

#include <string>

#include "engine/error.h"

namespace vmp {

std::vector<float> LatentBasis::moved(const std::vector<float>& mu, const double* d) const {
  std::vector<float> out = mu;
  for (uint32_t c = 0; c < Z; ++c) {
    double sum = 0;
    for (uint32_t i = 0; i < K; ++i) sum += d[i] * D[size_t(i) * Z + c];
    out[c] += float(sum);
  }
  return out;
}

double LatentBasis::along(uint32_t i, const std::vector<double>& v) const {
  double sum = 0;
  for (uint32_t c = 0; c < Z; ++c) sum += D[size_t(i) * Z + c] * v[c];
  return sum;
}

LatentBasis latent_basis(const Model& model, uint32_t latent, bool every_axis, const char* what) {
  LatentBasis b;
  b.Z = latent;
  const std::vector<float>& given = model.fit_directions();
  if (!given.empty() && !every_axis) {
    if (given.size() % latent) VMP_FAIL(std::string(what) + ": the model's fit directions are not of the latent's size");
    b.D.assign(given.begin(), given.end());
  } else {
    b.D.assign(size_t(latent) * latent, 0.0);
    for (uint32_t i = 0; i < latent; ++i) b.D[size_t(i) * latent + i] = 1.0;
  }
  b.K = uint32_t(b.D.size() / latent);
  return b;
}

}  // namespace vmp
