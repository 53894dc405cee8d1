// Placeholder source of pwclo_core while src/core/nn and src/core/train are empty.
