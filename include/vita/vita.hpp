#pragma once
/// @file
/// The umbrella header of vita's backend-neutral core: backend deduction and contract, the scalar
/// backend, errors and checks, losses, multi-hypothesis strategies, uncertainty, fusion, metrics and
/// the inference post-processing.
/// It never includes Eigen, xtensor or LibTorch: include the backend headers you use next to it.
///
/// @code
/// #include <vita/backend/eigen.hpp>   // or xtensor.hpp, torch.hpp
/// #include <vita/vita.hpp>
/// @endcode

#include <vita/config.hpp>
#include <vita/version.hpp>

#include <vita/backend/backend.hpp>
#include <vita/backend/check.hpp>
#include <vita/backend/contract.hpp>
#include <vita/backend/scalar.hpp>

#include <vita/core/check.hpp>
#include <vita/core/error.hpp>
#include <vita/core/shape.hpp>

#include <vita/loss/bce.hpp>
#include <vita/loss/focal.hpp>
#include <vita/loss/pdt.hpp>
#include <vita/loss/reduction.hpp>
#include <vita/loss/smooth_l1.hpp>
#include <vita/loss/ssi_depth.hpp>
#include <vita/loss/tversky.hpp>

#include <vita/strategy/amcl.hpp>
#include <vita/strategy/independent.hpp>
#include <vita/strategy/relaxed_wta.hpp>
#include <vita/strategy/schedule/constant.hpp>
#include <vita/strategy/schedule/exponential.hpp>
#include <vita/strategy/schedule/linear.hpp>
#include <vita/strategy/wta.hpp>

#include <vita/uncertainty/confidence.hpp>
#include <vita/uncertainty/entropy.hpp>
#include <vita/uncertainty/moments.hpp>
#include <vita/uncertainty/normalization.hpp>
#include <vita/uncertainty/stddev.hpp>
#include <vita/uncertainty/variance.hpp>

#include <vita/fusion/conservative_product.hpp>
#include <vita/fusion/min_of_factors.hpp>
#include <vita/fusion/semantic_only.hpp>
#include <vita/fusion/weighted_geometric_mean.hpp>

#include <vita/metrics/confusion.hpp>
#include <vita/metrics/pr_curve.hpp>

#include <vita/pipeline/postprocess.hpp>
