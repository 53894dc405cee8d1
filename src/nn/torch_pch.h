// Precompiled header for the libtorch translation units of pwclo_core (see cmake/PwcloTorch.cmake).
#pragma once
#include <torch/torch.h>
