// SPDX-License-Identifier: MIT
// The directions a Gauss-Newton fit moves a latent along (the fit to BlazePose's image points, the prior's fit
// to a motion): the model's fit directions (Model::fit_directions, a few principal directions of the prior's
// latents: a decode per direction a step) where it has them, else every axis of the latent.
#pragma once
#include <cstdint>
#include <vector>

#include "vmp/model/model.h"

namespace vmp {

struct LatentBasis {
  uint32_t K = 0, Z = 0;  // directions, the latent's size
  std::vector<double> D;  // [K, Z], orthonormal rows
  // mu + sum_i d_i D_i: a step along the directions, in the latent's own coordinates.
  std::vector<float> moved(const std::vector<float>& mu, const double* d) const;
  // D_i . v: a latent-sized vector along direction i.
  double along(uint32_t i, const std::vector<double>& v) const;
};

// `what` names the fit in the error for directions that are not of the latent's size.
LatentBasis latent_basis(const Model& model, uint32_t latent, bool every_axis, const char* what);

}  // namespace vmp
