"""The shipped control laws, one module each; importing a module registers
its law kind (drake_flex.kinds)."""
