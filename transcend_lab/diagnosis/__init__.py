"""diagnosis stage: hypotheses (backward), signatures (forward), refinement, engine,
diagnosability."""
