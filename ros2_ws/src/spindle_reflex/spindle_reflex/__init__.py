"""Spindle (K 4.4) and Prochazka Ia/II/Ib afferent models, conduction delay lines and the reciprocal reflex arc (K 4.7-4.8)."""
