"""Quarter car driven over a bump, then braked, with the RigidRingTire FMU stepped by hand
through fmpy's FMU2Slave (co-simulation at a 1 ms communication step).

    .venv/bin/python examples/fmu_quarter_car.py [--out out/fmu_examples]

The vehicle side (sprung and unsprung mass, suspension, wheel spin) is integrated here with
symplectic Euler at the communication step, positions first with the velocities handed to the
FMU (the FMU holds them over the step, so the wheel arrives where the tire expects it); the FMU returns the tire's force and moment on
the wheel centre. Forward speed is prescribed (10 m/s); the wheel spins freely, a 3 kN m brake
torque acts from 2.0 s to 2.6 s. Road: a 3 cm cosine bump 1 m long at x = 12 m.
Writes quarter_car.csv and prints a summary.
"""
import argparse
import math
import pathlib

from fmu_common import G, Tire, cleanup, open_fmu, static_tire_height, write_csv


def road(x):
    """Height and slope of the road at x."""
    x0, length, height = 12.0, 1.0, 0.03
    if x0 <= x <= x0 + length:
        u = (x - x0) / length
        return 0.5 * height * (1 - math.cos(2 * math.pi * u)), 0.5 * height * 2 * math.pi / length * math.sin(2 * math.pi * u)
    return 0.0, 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/fmu_examples")
    a = ap.parse_args()

    load = 18911.0                      # static wheel load of the set, N
    m_u, I_w = 150.0, 10.0              # unsprung mass (wheel, hub, axle share), kg; wheel inertia, kg m^2
    m_s = load / G - m_u                # sprung mass carried by this corner
    k_s = 300e3                         # suspension spring, N/m
    c_s = 2 * 0.3 * math.sqrt(k_s * m_s)  # 30 % damping
    v, h, t_end, rr = 10.0, 1e-3, 4.0, 0.502

    z_u = static_tire_height(load)      # wheel centre at its static height
    z_s = z_u + 0.5 - m_s * G / k_s     # spring (free length 0.5 m) compressed by the body's weight
    vz_s = vz_u = 0.0
    omega = v / rr

    d, md = open_fmu()
    tire = Tire(d, md, "corner", inputs={"wheel.pos.z": z_u, "wheel.lin_vel.x": v, "wheel.ang_vel.y": omega})
    out = tire.get()
    rows = []
    t = 0.0
    for i in range(int(round(t_end / h))):
        t = i * h
        x = v * t
        zr, slope = road(x)
        n = (-slope, 0.0, 1.0)
        inputs = {"wheel.pos.x": x, "wheel.pos.z": z_u, "wheel.lin_vel.x": v, "wheel.lin_vel.z": vz_u,
                  "wheel.ang_vel.y": omega, "terrain.height": zr, "terrain.normal.x": n[0], "terrain.normal.z": n[2]}
        out = tire.step(t, h, inputs)
        # vehicle side over the same step: positions advance with the velocities the tire was
        # given (so the wheel ends where the tire's zero-order hold put it), then the
        # velocities with the forces at the end of the step (symplectic Euler)
        z_u += h * vz_u
        z_s += h * vz_s
        f_susp = k_s * (0.5 - (z_s - z_u)) + c_s * (vz_u - vz_s)   # suspension force pushing the masses apart
        brake = 3000.0 if 2.0 <= t < 2.6 else 0.0
        vz_u += h * (out["force.z"] - f_susp - m_u * G) / m_u
        vz_s += h * (f_susp - m_s * G) / m_s
        omega += h * (out["moment.y"] - brake * math.copysign(1.0, omega)) / I_w
        rows.append({"time": t + h, "x": x, "road": zr, "z_wheel": z_u, "z_body": z_s, "omega": omega,
                     **{k: out[k] for k in ("force.x", "force.z", "moment.y", "slip.kappa", "radius.loaded")}})
    tire.close()
    cleanup(d)
    path = pathlib.Path(a.out) / "quarter_car.csv"
    write_csv(path, rows)
    fz = [r["force.z"] for r in rows]
    fx = [r["force.x"] for r in rows]
    kap = [r["slip.kappa"] for r in rows]
    print(f"quarter car, {len(rows)} co-simulation steps of {h * 1e3:g} ms -> {path}")
    print(f"  static Fz {fz[int(1.0 / h)]:.0f} N (wheel load {load:.0f} N)")
    print(f"  over the bump: Fz {min(fz):.0f} .. {max(fz):.0f} N")
    print(f"  braking: Fx down to {min(fx):.0f} N, slip ratio down to {min(kap):.3f}")


if __name__ == "__main__":
    main()
