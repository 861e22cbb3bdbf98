"""Make the bundled example trace ``infomotiv/data/example_pole_angle.npy``.

A damped pendulum (the cart-pole's pole on a fixed pivot) driven by a weak
periodic torque, hanging down at the start, integrated with RK4 at dt = 0.01 s
for T = 2000 steps (20 s, as an episode of the paper's cart-pole task). The
recorded sensor is the pole angle wrapped to (-pi, pi], 0 = upright.

Run: python scripts/make_example_trace.py
"""

from pathlib import Path

import numpy as np

G, L, DAMP, DRIVE, OMEGA, DT, T = 9.8, 0.5, 0.05, 14.0, 4.2, 0.01, 2000


def deriv(t: float, y: np.ndarray) -> np.ndarray:
    th, om = y
    # theta = 0 upright: gravity pushes away from the top
    return np.array([om, (G / L) * np.sin(th) - DAMP * om + DRIVE * np.sin(OMEGA * t)])


def main() -> None:
    y = np.array([np.pi, 0.0])
    out = np.empty(T)
    for i in range(T):
        t = i * DT
        k1 = deriv(t, y)
        k2 = deriv(t + DT / 2, y + DT / 2 * k1)
        k3 = deriv(t + DT / 2, y + DT / 2 * k2)
        k4 = deriv(t + DT, y + DT * k3)
        y = y + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[i] = np.pi - np.mod(np.pi - y[0], 2 * np.pi)  # wrap to (-pi, pi]
    path = Path(__file__).resolve().parents[1] / "infomotiv" / "data" / "example_pole_angle.npy"
    np.save(path, out)
    print(f"wrote {path} ({T} samples, range {out.min():.3f} .. {out.max():.3f})")


if __name__ == "__main__":
    main()
