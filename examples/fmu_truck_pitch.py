"""Two-axle truck in the pitch plane driving from rigid road onto sand, co-simulated with fmpy's
FMU2Slave at a 1 ms communication step, on either of two soils:

- `--soil springs` (the default): the thesis's dense sand, a linear spring in series with the
  tread (Slade 2009, section 4): one RigidRingTire FMU per axle, whose `terrain.surface` input
  switches from 0 (rigid_road) to 1 (dense_sand, the set's file order) when the axle crosses the
  sand's edge;
- `--soil deformable`: the deformable dense sand (ring_model::deformable: plastic sinkage, ruts,
  multi-pass): one RigidRingTireSet FMU with four wheels (left and right of each axle) on one
  shared terrain, each wheel's `terrain.surface` switching from 0 (rigid_road) to -1 (the
  deformable terrain) at the edge; the rear wheels run in the front wheels' ruts.

    .venv/bin/python examples/fmu_truck_pitch.py [--soil springs|deformable] [--params NAME] [--pressure PA]
                                                  [--out out/fmu_examples] [--t-end 14]

`--params` names any set the FMU ships (resources/param_sets/<name>.toml; default the corrected
thesis set) and `--pressure` the inflation pressure of a set tabulated over pressure (Pa; 0: its
nominal one), e.g. `--params rhd_315_80r22_5_fe_pressures --pressure 482633 --soil deformable`
(70 psi). The springs soil needs a set with a `dense_sand` surface; the deformable one takes the
tire of the set's rigid road. The wheels start at the corrected set's static height: another
tire settles within the first second, before the sand.

Vehicle (integrated here, symplectic Euler at the communication step): body heave and pitch
(ISO 8855: pitch about +y, nose down positive), forward motion, two axles with suspension
springs and dampers, unsprung masses and wheel spin. Each axle carries two tires. The rear axle
is driven by a speed controller (8 m/s) with a torque limit and traction control (rear slip
below 0.3); the sand starts at x = 30 m.

Writes truck_pitch.csv and truck_pitch.png (speed, sinkage, wheel forces; with the deformable
soil truck_sand.csv and truck_sand.png, with the rut depth per axle), prints a summary.
"""
import argparse
import math
import pathlib

from fmu_common import (G, Tire, TireSet, check_pressure, cleanup, open_fmu, open_set_fmu, set_surfaces,
                        static_tire_height, write_csv)

RIGID, SAND = 0, 1  # indices of the shipped set's surfaces (file order)
PARAMETERS = {}     # the FMUs' parameter_set and inflation_pressure (main sets them)
DEFORMABLE = -1     # RigidRingTireSet: the wheel on the shared deformable terrain
TRACK = 1.0         # half the track width, m (the deformable soil's wheels at y = +-TRACK)


class SpringSoil:
    """One RigidRingTire per axle, counted twice (the thesis's soil springs under sand)."""

    def __init__(self, axles, inputs):
        self.d, md = open_fmu()
        check_pressure(self.d, PARAMETERS["parameter_set"], PARAMETERS["inflation_pressure"])
        surfaces = set_surfaces(self.d, PARAMETERS["parameter_set"])
        if list(surfaces[:2]) != ["rigid_road", "dense_sand"]:
            cleanup(self.d)
            raise SystemExit(f"set {PARAMETERS['parameter_set']} has surfaces {surfaces}: the springs soil needs "
                             "rigid_road and dense_sand (use --soil deformable)")
        self.tires = [Tire(self.d, md, ax["name"], parameters=PARAMETERS,
                           inputs=dict(i, **{"terrain.surface": RIGID}))
                      for ax, i in zip(axles, inputs)]

    def step(self, t, h, inputs, on_sand):
        outs = []
        for tire, inp, sand in zip(self.tires, inputs, on_sand):
            o = tire.step(t, h, dict(inp, **{"terrain.surface": SAND if sand else RIGID}))
            outs.append(dict(o, **{k: 2 * o[k] for k in ("force.x", "force.z", "moment.y")}, **{"contact.rut_depth": 0.0}))
        return outs

    def close(self):
        for tire in self.tires:
            tire.close()
        cleanup(self.d)


class DeformableSoil:
    """One RigidRingTireSet: wheels 0, 1 the front axle's left and right tires, 2, 3 the rear's,
    on one deformable dense sand (the rear wheels in the front wheels' ruts)."""

    def __init__(self, axles, inputs):
        self.d, md = open_set_fmu()
        check_pressure(self.d, PARAMETERS["parameter_set"], PARAMETERS["inflation_pressure"])
        self.set = TireSet(self.d, md, "truck", 4, parameters=dict(PARAMETERS, terrain_soil="dense_sand"),
                           inputs=self.wheels(inputs, [False] * len(axles)))

    @staticmethod
    def wheels(inputs, on_sand):
        return [dict(inp, **{"pos.y": y, "terrain.surface": DEFORMABLE if sand else RIGID})
                for inp, sand in zip(inputs, on_sand) for y in (TRACK, -TRACK)]

    def step(self, t, h, inputs, on_sand):
        o = self.set.step(t, h, self.wheels(inputs, on_sand))
        summed = ("force.x", "force.z", "moment.y")
        return [dict(o[2 * a], **{k: o[2 * a][k] + o[2 * a + 1][k] for k in summed}) for a in range(len(inputs))]

    def close(self):
        tiles = self.set.s.getInteger([self.set.vr["terrain.tiles"]])[0]
        print(f"  terrain: {tiles} tiles of 16 x 16 cells touched ({tiles * 256 * 3 * 8 / 1e6:.1f} MB of cell state)")
        self.set.close()
        cleanup(self.d)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--soil", choices=["springs", "deformable"], default="springs")
    ap.add_argument("--params", default="rhd_315_80r22_5_corrected", help="a set the FMU ships")
    ap.add_argument("--pressure", type=float, default=0.0, help="inflation pressure, Pa (0: the set's nominal)")
    ap.add_argument("--out", default="out/fmu_examples")
    ap.add_argument("--t-end", type=float, default=14.0)
    ap.add_argument("--no-plot", action="store_true")
    args = ap.parse_args()
    PARAMETERS.update(parameter_set=args.params, inflation_pressure=args.pressure)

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

    deformable = args.soil == "deformable"
    pre = "" if deformable else "wheel."  # the set's per-wheel names drop the single tire's `wheel.`
    def tire_inputs():
        return [{f"{pre}pos.x": x + ax["l"], f"{pre}pos.z": ax["z"], f"{pre}lin_vel.x": vx, f"{pre}lin_vel.z": ax["vz"],
                 f"{pre}ang_vel.y": ax["omega"]} for ax in axles]
    # static_load: the set's nominal 18.9 kN
    tires = (DeformableSoil if deformable else SpringSoil)(axles, tire_inputs())
    rows = []
    for i in range(int(round(t_end / h))):
        t = i * h
        outs = tires.step(t, h, tire_inputs(), [x + ax["l"] >= x_sand for ax in axles])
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
            fx = o["force.x"]  # both tires of the axle
            fz_body += f
            my_body += -l * f + (ax["z"] - z_b) * fx    # vertical and (at wheel-centre height) longitudinal loads
            fx_total += fx
            ax["vz"] += h * (o["force.z"] - f - m_u * G) / m_u
            drive = torque / n_tires if ax["name"] == "rear" else 0.0
            ax["omega"] += h * (o["moment.y"] / n_tires + drive) / I_w  # per tire
        vx += h * fx_total / M
        vz_b += h * (fz_body - M_s * G) / M_s
        w_theta += h * my_body / I_y
        row = {"time": t + h, "x": x, "speed": vx, "body_z": z_b, "pitch": theta, "drive_torque": torque}
        for ax, o in zip(axles, outs):
            p = ax["name"]
            row.update({f"{p}.force.x": o["force.x"] / n_tires, f"{p}.force.z": o["force.z"] / n_tires,
                        f"{p}.sinkage": o["contact.sinkage"], f"{p}.rut_depth": o["contact.rut_depth"],
                        f"{p}.kappa": o["slip.kappa"], f"{p}.omega": ax["omega"]})
        rows.append(row)
    tires.close()

    name = "truck_sand" if deformable else "truck_pitch"
    out = pathlib.Path(args.out)
    write_csv(out / f"{name}.csv", rows)
    n_fmu = "1 tire-set FMU of 4 wheels" if deformable else "2 tire FMUs"
    print(f"truck ({args.params}, pressure {args.pressure or 'nominal'}) on {args.soil} dense sand, {len(rows)} steps of {h * 1e3:g} ms, {n_fmu} -> {out / (name + '.csv')}")
    summary(rows, x_sand)
    if not args.no_plot:
        plot(rows, out, name, args.soil, x_sand)


def window(rows, key, t0, t1):
    v = [r[key] for r in rows if t0 <= r["time"] < t1]
    return (min(v), max(v)) if v else (float("nan"), float("nan"))


def summary(rows, x_sand):
    """Road and sand states, and how the front tire's load behaves after the sand's edge."""
    on_road = [r for r in rows if r["x"] + 2.0 < x_sand and r["time"] > 1.0]
    on_sand = [r for r in rows if r["x"] - 2.0 > x_sand + 5.0]
    if on_road:
        r = on_road[-1]
        print(f"  road (x = {r['x']:.1f} m): speed {r['speed']:.2f} m/s, Fz front/rear {r['front.force.z']:.0f}/{r['rear.force.z']:.0f} N per tire, "
              f"drive torque {r['drive_torque']:.0f} N m, sinkage {r['rear.sinkage'] * 1e3:.1f} mm")
    if on_sand:
        r = on_sand[-1]
        vmin = min(q["speed"] for q in on_sand)
        print(f"  sand (x = {r['x']:.1f} m): speed {r['speed']:.2f} m/s (lowest {vmin:.2f}), Fz front/rear {r['front.force.z']:.0f}/{r['rear.force.z']:.0f} N, "
              f"sinkage front/rear {r['front.sinkage'] * 1e3:.1f}/{r['rear.sinkage'] * 1e3:.1f} mm, "
              f"rut front/rear {r['front.rut_depth'] * 1e3:.1f}/{r['rear.rut_depth'] * 1e3:.1f} mm, "
              f"rear slip {r['rear.kappa']:.3f}, drive torque {r['drive_torque']:.0f} N m")
    entry = next((r["time"] for r in rows if r["x"] + 2.0 >= x_sand), None)
    if entry is None:
        return
    lo, hi = window(rows, "front.force.z", entry, entry + 0.5)
    sk = [r["front.sinkage"] for r in rows if entry <= r["time"] < entry + 1.0]
    print(f"  front tire at the sand's edge (t = {entry:.2f} s): Fz {lo:.0f} ... {hi:.0f} N in the first 0.5 s, "
          f"sinkage peak {max(sk) * 1e3:.1f} mm in the first 1 s")
    for t0 in (1.0, 2.0, 3.0, 6.0, 9.0):
        lo, hi = window(rows, "front.force.z", entry + t0, entry + t0 + 1.0)
        slo, shi = window(rows, "front.sinkage", entry + t0, entry + t0 + 1.0)
        print(f"    {t0:.0f}-{t0 + 1:.0f} s after: front Fz peak to peak {hi - lo:.0f} N, sinkage {slo * 1e3:.1f} ... {shi * 1e3:.1f} mm")


def plot(rows, out, name, soil, x_sand):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    deformable = soil == "deformable"
    t = [r["time"] for r in rows]
    panels = ["speed, m/s", "sinkage, mm"] + (["rut depth, mm"] if deformable else []) + ["Fz per tire, kN", "Fx per tire, kN"]
    fig, axs = plt.subplots(len(panels), 1, figsize=(9, 2.5 * len(panels)), sharex=True)
    axs[0].plot(t, [r["speed"] for r in rows])
    how = ("deformable dense sand, RigidRingTireSet (4 wheels, one terrain)" if deformable
           else "dense sand (soil springs), RigidRingTire FMU per axle")
    axs[0].set_title(f"Two-axle truck, rigid road onto {how} at x = {x_sand:g} m", fontsize=10)
    keys = ["sinkage"] + (["rut_depth"] if deformable else []) + ["force.z", "force.x"]
    scale = {"sinkage": 1e3, "rut_depth": 1e3, "force.z": 1e-3, "force.x": 1e-3}
    for a, k in zip(axs[1:], keys):
        for p in ("front", "rear"):
            a.plot(t, [r[f"{p}.{k}"] * scale[k] for r in rows], label=p)
        a.legend()
    for a, label in zip(axs, panels):
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
    axs[-1].set_xlabel("time, s")
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=100)
    print(f"  plot: {out / (name + '.png')}")
    if deformable:
        fig, ax = plt.subplots(figsize=(9, 3.5))
        for p, l, what in (("front", 2.0, "front tire: sinkage"), ("rear", -2.0, "rear tire: sinkage")):
            ax.plot([r["x"] + l for r in rows], [r[f"{p}.sinkage"] * 1e3 for r in rows], label=what)
        for p, l, what in (("front", 2.0, "rut after the front tire"), ("rear", -2.0, "rut after the rear tire (2 passes)")):
            ax.plot([r["x"] + l for r in rows], [r[f"{p}.rut_depth"] * 1e3 for r in rows], "--", label=what)
        ax.axvline(x_sand, color="k", lw=0.8)
        ax.invert_yaxis()
        ax.set_xlabel("axle position x, m")
        ax.set_ylabel("depth below the undisturbed sand, mm")
        ax.set_title("The rut of the left wheels: each tire's sinkage and the rut it leaves", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / f"{name}_rut.png", dpi=100)
        print(f"  plot: {out / (name + '_rut.png')}")

if __name__ == "__main__":
    main()
