"""model stage: bond graphs, temporal causal graphs, the cooling system's diagnosis model."""
