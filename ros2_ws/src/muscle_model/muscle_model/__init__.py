"""Muscle geometry (lengths, velocities, moment arms) and force models: linear Hill (K 4.3)."""
