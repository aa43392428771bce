"""The shipped arms, one module each; importing a module registers its
plant kind (drake_flex.kinds)."""
