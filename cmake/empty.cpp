// Placeholder source of pwclo_net while src/nn and src/train are empty.
