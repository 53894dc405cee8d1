// Precompiled header for the libtorch translation units of pwclo_net (see cmake/PwcloTorch.cmake).
#pragma once
#include <torch/torch.h>
