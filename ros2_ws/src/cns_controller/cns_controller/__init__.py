"""CNS gain programming (K 4.11-4.15), on-line velocity-gain schedule, delayed-reflex amplification, reference generation."""
