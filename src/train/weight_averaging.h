// Stochastic Weight Averaging (Izmailov et al., "Averaging Weights Leads to Wider Optima and
// Better Generalization", UAI 2018): the mean of the parameters of several models saved along
// one training run.
//
// Why PWCLO-Net needs it: at the learning rates a few CPU hours allow, the weights random-walk
// from step to step, and with them a bias of the predicted pose that is the same for every input
// (pwclo_eval's one-pair rotation bias on the validation sequence: a few hundredths of a degree
// per pair in pitch and roll, changing sign between models validated 200 steps apart;
// docs/model-card.md). A bias adds up along a trajectory and dominated r_rel; the mean of models
// from different steps averages it out. The BatchNorm statistics of the averaged weights are then
// estimated afresh (precise_batchnorm.h).
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "nn/pwclo_net.h"

namespace pcl_pwclo {

/// Loads every model (all of one config: an error names the first that differs) and returns the
/// mean of their parameters and buffers (BatchNorm running statistics included).
nn::PwcloNet averageWeights(const std::vector<std::string>& model_paths);

}  // namespace pcl_pwclo
