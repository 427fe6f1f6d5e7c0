"""Rigid-body plants (forearm K4; torso K3/K5 and primate arm later) and the plant node that owns /clock."""
