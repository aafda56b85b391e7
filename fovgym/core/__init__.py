"""The base helpers of fovgym: errors, the angle wrap, atomic files, the disk cache, progress
lines, the timer, shipped data files and the checked config reader (no numpy-heavy code,
no PyBullet, no Gymnasium).
"""
