"""MBMAP engine: batched modular Newton–Euler dynamics (numpy/scipy only).

Layering: nothing here imports Qt, h5py or any file format. Arrays are shaped (N, ...) over
samples; the only Python loops are over modules and bodies.
"""
