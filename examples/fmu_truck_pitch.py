"""Two-axle truck in the pitch plane driving from rigid road onto dense sand, one
RigidRingTire FMU per axle, co-simulated with fmpy's FMU2Slave at a 1 ms communication step.

    .venv/bin/python examples/fmu_truck_pitch.py [--out out/fmu_examples] [--t-end 14]

Vehicle (integrated here, symplectic Euler at the communication step): body heave and pitch
(ISO 8855: pitch about +y, nose down positive), forward motion, two axles with suspension
springs and dampers, unsprung masses and wheel spin. Each axle carries two tires, represented
by one tire FMU whose force and moment are counted twice. The rear axle is driven by a speed
controller (8 m/s) with a torque limit and traction control (rear slip below 0.3); the sand starts at x = 30 m, and each tire switches
its `terrain.surface` input (0 rigid_road, 1 dense_sand: the set's file order) when its own
axle crosses that point.

Writes truck_pitch.csv and truck_pitch.png (speed, sinkage, wheel forces), prints a summary.
"""
import argparse
import math
import pathlib

from fmu_common import G, Tire, cleanup, open_fmu, static_tire_height, write_csv

RIGID, SAND = 0, 1  # indices of the shipped set's surfaces (file order)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/fmu_examples")
    ap.add_argument("--t-end", type=float, default=14.0)
    ap.add_argument("--no-plot", action="store_true")
    args = ap.parse_args()

    # vehicle
    M_s, I_y = 6500.0, 20000.0            # sprung mass, kg; pitch inertia, kg m^2
    axles = [dict(name="front", l=2.0), dict(name="rear", l=-2.0)]   # x of the axle from the CG, m
    n_tires, m_u, I_w = 2, 600.0, 10.0    # tires per axle; unsprung mass per axle, kg; wheel inertia per tire, kg m^2
    k_s, L0 = 600e3, 0.6                  # suspension per axle: spring N/m, free length m
    c_s = 2 * 0.3 * math.sqrt(k_s * M_s / 2)
    h_cg = 1.2                            # CG height above the ground, m
    v_ref, kp, T_max = 8.0, 20000.0, 15e3  # speed controller: N m per m/s, torque limit on the rear axle N m
    x_sand, h, t_end, rr = 30.0, 1e-3, args.t_end, 0.502
    M = M_s + 2 * m_u

    # static state
    f_static = M_s * G / 2                      # suspension force per axle
    load = (f_static + m_u * G) / n_tires       # static load per tire
    for ax in axles:
        ax.update(z=static_tire_height(load), vz=0.0, omega=v_ref / rr)
    z_b = axles[0]["z"] + L0 - f_static / k_s
    vz_b = theta = w_theta = 0.0
    x, vx = 0.0, v_ref
    tc = 1.0

    d, md = open_fmu()
    tires = []
    for ax in axles:
        inputs = {"wheel.pos.z": ax["z"], "wheel.lin_vel.x": vx, "wheel.ang_vel.y": ax["omega"], "terrain.surface": RIGID}
        tires.append(Tire(d, md, ax["name"], inputs=inputs))  # static_load: the set's nominal 18.9 kN
    rows = []
    for i in range(int(round(t_end / h))):
        t = i * h
        outs = []
        for ax, tire in zip(axles, tires):
            xa = x + ax["l"]
            outs.append(tire.step(t, h, {
                "wheel.pos.x": xa, "wheel.pos.z": ax["z"], "wheel.lin_vel.x": vx, "wheel.lin_vel.z": ax["vz"],
                "wheel.ang_vel.y": ax["omega"], "terrain.surface": SAND if xa >= x_sand else RIGID}))
        # positions first, with the velocities the tires were given
        x += h * vx
        z_b += h * vz_b
        theta += h * w_theta
        for ax in axles:
            ax["z"] += h * ax["vz"]
        # forces at the end of the step
        torque = min(max(kp * (v_ref - vx) + 2600.0, 0.0), T_max)  # feed-forward for the road's rolling resistance
        # traction control: cut the torque when the rear slip passes 0.3 (filtered over 50 ms)
        target = min(1.0, max(0.0, 1.0 - (outs[1]["slip.kappa"] - 0.3) / 0.2))
        tc += h / 0.05 * (target - tc)
        torque *= tc
        fz_body, my_body, fx_total = 0.0, 0.0, 0.0
        for ax, o in zip(axles, outs):
            l = ax["l"]
            f = k_s * (L0 - (z_b - l * theta - ax["z"])) + c_s * (ax["vz"] - (vz_b - l * w_theta))  # compression
            fx = n_tires * o["force.x"]
            fz_body += f
            my_body += -l * f + (ax["z"] - z_b) * fx    # vertical and (at wheel-centre height) longitudinal loads
            fx_total += fx
            ax["vz"] += h * (n_tires * o["force.z"] - f - m_u * G) / m_u
            drive = torque / n_tires if ax["name"] == "rear" else 0.0
            ax["omega"] += h * (o["moment.y"] + drive) / I_w
        vx += h * fx_total / M
        vz_b += h * (fz_body - M_s * G) / M_s
        w_theta += h * my_body / I_y
        row = {"time": t + h, "x": x, "speed": vx, "body_z": z_b, "pitch": theta, "drive_torque": torque}
        for ax, o in zip(axles, outs):
            p = ax["name"]
            row.update({f"{p}.force.x": o["force.x"], f"{p}.force.z": o["force.z"], f"{p}.sinkage": o["contact.sinkage"],
                        f"{p}.kappa": o["slip.kappa"], f"{p}.omega": ax["omega"]})
        rows.append(row)
    for tire in tires:
        tire.close()
    cleanup(d)

    out = pathlib.Path(args.out)
    write_csv(out / "truck_pitch.csv", rows)
    on_road = [r for r in rows if r["x"] + 2.0 < x_sand and r["time"] > 1.0]
    on_sand = [r for r in rows if r["x"] - 2.0 > x_sand + 5.0]
    print(f"truck, {len(rows)} steps of {h * 1e3:g} ms, 2 tire FMUs -> {out / 'truck_pitch.csv'}")
    if on_road:
        r = on_road[-1]
        print(f"  road (x = {r['x']:.1f} m): speed {r['speed']:.2f} m/s, Fz front/rear {r['front.force.z']:.0f}/{r['rear.force.z']:.0f} N per tire, "
              f"drive torque {r['drive_torque']:.0f} N m, sinkage {r['rear.sinkage'] * 1e3:.1f} mm")
    if on_sand:
        r = on_sand[-1]
        vmin = min(q["speed"] for q in on_sand)
        print(f"  sand (x = {r['x']:.1f} m): speed {r['speed']:.2f} m/s (lowest {vmin:.2f}), Fz front/rear {r['front.force.z']:.0f}/{r['rear.force.z']:.0f} N, "
              f"sinkage front/rear {r['front.sinkage'] * 1e3:.1f}/{r['rear.sinkage'] * 1e3:.1f} mm, rear slip {r['rear.kappa']:.3f}, drive torque {r['drive_torque']:.0f} N m")
    if not args.no_plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        t = [r["time"] for r in rows]
        fig, axs = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
        axs[0].plot(t, [r["speed"] for r in rows])
        axs[0].set_ylabel("speed, m/s")
        axs[0].set_title("Two-axle truck, rigid road onto dense sand at x = 30 m (RigidRingTire FMU per axle)")
        for p in ("front", "rear"):
            axs[1].plot(t, [r[f"{p}.sinkage"] * 1e3 for r in rows], label=p)
            axs[2].plot(t, [r[f"{p}.force.z"] / 1e3 for r in rows], label=p)
            axs[3].plot(t, [r[f"{p}.force.x"] / 1e3 for r in rows], label=p)
        axs[1].set_ylabel("sinkage, mm")
        axs[2].set_ylabel("Fz per tire, kN")
        axs[3].set_ylabel("Fx per tire, kN")
        axs[3].set_xlabel("time, s")
        for a in axs[1:]:
            a.legend()
        for a in axs:
            a.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / "truck_pitch.png", dpi=100)
        print(f"  plot: {out / 'truck_pitch.png'}")


if __name__ == "__main__":
    main()
