"""The scenes of the paper's figures (examples/figures/), installed as package data: springnet figures runs them."""
