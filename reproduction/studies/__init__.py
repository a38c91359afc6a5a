"""Studies that run many finite-element computations: post-buckling branches, which branch a balloon takes."""
