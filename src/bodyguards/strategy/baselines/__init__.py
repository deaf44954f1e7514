"""Baselines of the paper's Table I (TARE, POI, FSMP, ETC, TTC, N-PRZ) as simulator strategies."""
