"""Afferent rates to spinal segment activity C5-T1 (P 3.5, Table 3.3)."""
