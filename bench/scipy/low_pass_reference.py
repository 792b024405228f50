"""Reference for tests/filters.rs: scipy's zero-phase 4th-order Butterworth low-pass
(butter(4, fc, fs=fs, output="sos") run by sosfiltfilt) on a deck-acceleration-like signal.

    python bench/scipy/low_pass_reference.py > tests/data/low_pass_reference.csv

Needs numpy and scipy (checked with scipy 1.17.1). The signal: 2 000 samples at 1 kHz of
sines at 4, 22, 61 and 180 Hz plus seeded noise; cutoff 30 Hz (EN 1990's lower bound).
"""
import numpy as np
import scipy
from scipy.signal import butter, sosfiltfilt

fs, fc, n = 1000.0, 30.0, 2000
t = np.arange(n) / fs
rng = np.random.default_rng(7)
x = (0.8 * np.sin(2 * np.pi * 4 * t) + 0.5 * np.sin(2 * np.pi * 22 * t + 0.3)
     + 0.6 * np.sin(2 * np.pi * 61 * t + 1.1) + 0.4 * np.sin(2 * np.pi * 180 * t) + 0.1 * rng.standard_normal(n))
sos = butter(4, fc, fs=fs, output="sos")
y = sosfiltfilt(sos, x)
print(f"# scipy {scipy.__version__}: sosfiltfilt(butter(4, {fc}, fs={fs}, output='sos'), x)")
print("# sos: " + " ".join(repr(float(v)) for v in sos.ravel()))
print("x,y")
for a, b in zip(x, y):
    print(f"{float(a)!r},{float(b)!r}")
