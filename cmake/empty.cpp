// Placeholder source of pwclo_core while src/nn and src/train are empty.
