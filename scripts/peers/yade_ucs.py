# Yade on rockcreep's bonded specimen (scripts/bench_peers.sh): the same balls, the same bonded pairs, the same
# time step, damping and platen speed, N timed steps after a warm-up. Run by Yade's own interpreter:
#   yade -jT -n -x scripts/peers/yade_ucs.py DIR [STEPS [WARMUP]]
# DIR holds what benchmarks/peers_rockcreep wrote: specimen.csv, bonds.csv, setup.json. Prints one line:
#   yade threads=T balls=B bonds=K steps=N wall_s=S psps=P platen_force_N=F bonds_after=K2
#
# Model (the closest Yade has to PFC's linear parallel bond): CohFrictMat spheres, Ig2_Sphere_Sphere_ScGeom6D,
# Ip2_CohFrictMat_CohFrictMat_CohFrictPhys and Law2_ScGeom6D_CohFrictPhys_CohesionMoment with
# momentRotationLaw: a bond carries normal and shear force and bending and twisting moment, breaks in tension
# (Fn > sigma_c A) or shear (|Fs| > c A + Fn tan(phi_contact)), and leaves a frictional contact. Yade has one
# spring per pair where PFC has the contact and the bond in parallel, so each bond's springs are set by hand
# to the sum of rockcreep's: kn = (E* + Ebar*) A/L, ks = (E*/kappa* + Ebar*/kappabar*) A/L (A = pi min(R)^2,
# L = R1 + R2), bending kr = Ebar*/L I, twisting ktw = Ebar*/(kappabar* L) J. A bond starts without force across
# a gap (unp = penetration) and with rockcreep's contact force where the balls overlap (unp = half of it, as
# the single spring is twice the contact's). New (unbonded) contacts use Yade's own stiffness from the
# material (kn = 2 E R1 R2/(R1 + R2)) with E = pi E*/2, which gives rockcreep's kn for equal radii.
# Platens: two fixed boxes whose faces sit at the platen heights, moved at the platen speed by the integrator.
# Damping: NewtonIntegrator's damping is Cundall's local non-viscous damping, alpha = rockcreep's.
import csv
import json
import math
import os
import sys
import time

from yade import O, utils
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, CohFrictMat, ForceResetter, Ig2_Box_Sphere_ScGeom6D,
                          Ig2_Sphere_Sphere_ScGeom6D, InsertionSortCollider, InteractionLoop,
                          Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                          NewtonIntegrator)

folder = sys.argv[1]
threads = O.numThreads  # what `yade -jT` gave it (OpenMP)
setup = json.load(open(os.path.join(folder, "setup.json")))
balls = [(float(r["x_m"]), float(r["y_m"]), float(r["z_m"]), float(r["radius_m"]))
         for r in csv.DictReader(open(os.path.join(folder, "specimen.csv")))]
bonds = [(int(r["i"]), int(r["j"])) for r in csv.DictReader(open(os.path.join(folder, "bonds.csv")))]
steps = int(sys.argv[2]) if len(sys.argv) > 2 else int(setup["steps"])
warmup = int(sys.argv[3]) if len(sys.argv) > 3 else int(setup["warmup"])

E, kappa = setup["contact_modulus_Pa"], setup["contact_kratio"]
Eb, kappab = setup["bond_modulus_Pa"], setup["bond_kratio"]
lam = setup["bond_radius_multiplier"]
sigma_c, cohesion = setup["bond_tensile_strength_Pa"], setup["bond_shear_strength_Pa"]
rho = setup["density_kg_m3"] * setup["density_scale"]

ball_mat = O.materials.append(CohFrictMat(young=math.pi * E / 2, poisson=1.0 / kappa, density=rho,
                                          frictionAngle=math.atan(setup["friction"]), isCohesive=True,
                                          momentRotationLaw=True, normalCohesion=0, shearCohesion=0,
                                          etaRoll=-1, etaTwist=-1))
platen_mat = O.materials.append(CohFrictMat(young=math.pi * E / 2, poisson=1.0 / kappa, density=rho,
                                            frictionAngle=math.atan(setup["platen_friction"]), isCohesive=False,
                                            momentRotationLaw=False))

ids = [O.bodies.append(utils.sphere((x, y, z), r, material=ball_mat)) for (x, y, z, r) in balls]
R = setup["specimen_radius_m"]
t = 0.5 * R  # half thickness of a platen box
bottom = O.bodies.append(utils.box((0, 0, setup["platen_bottom_z_m"] - t), (2 * R, 2 * R, t), fixed=True,
                                   material=platen_mat, wire=True))
top = O.bodies.append(utils.box((0, 0, setup["platen_top_z_m"] + t), (2 * R, 2 * R, t), fixed=True,
                                material=platen_mat, wire=True))

newton = NewtonIntegrator(damping=setup["local_damping"], gravity=(0, 0, 0))
law = Law2_ScGeom6D_CohFrictPhys_CohesionMoment()
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(), Ig2_Box_Sphere_ScGeom6D()],
                    [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=False, setCohesionOnNewContacts=False)],
                    [law]),
    newton,
]
O.dt = setup["timestep_s"]

# The bonds, on rockcreep's pairs, with rockcreep's summed stiffnesses and strengths.
for (i, j) in bonds:
    I = utils.createInteraction(ids[i], ids[j])
    ri, rj = balls[i][3], balls[j][3]
    rbar = lam * min(ri, rj)
    A, Ib, J = math.pi * rbar ** 2, math.pi * rbar ** 4 / 4, math.pi * rbar ** 4 / 2
    Ac = math.pi * min(ri, rj) ** 2
    L = ri + rj
    p = I.phys
    p.kn = (E * Ac + Eb * A) / L
    p.ks = (E / kappa * Ac + Eb / kappab * A) / L
    p.kr = Eb / L * Ib
    p.ktw = Eb / (kappab * L) * J
    p.cohesionBroken = False
    p.initCohesion = False
    p.fragile = True
    p.unpMax = -1  # break on force only
    p.normalAdhesion = sigma_c * A
    p.shearAdhesion = cohesion * A
    p.momentRotationLaw = True
    pen = I.geom.penetrationDepth
    p.unp = pen if pen < 0 else 0.5 * pen

v = setup["platen_speed_m_s"]
O.bodies[bottom].state.vel = (0, 0, v)
O.bodies[top].state.vel = (0, 0, -v)


def intact():
    n = 0
    for I in O.interactions:
        if I.isReal and I.id1 < len(ids) and I.id2 < len(ids) and not I.phys.cohesionBroken:
            n += 1
    return n


bonds_before = intact()
O.run(warmup, True)
start = time.time()
O.run(steps, True)
wall = time.time() - start
force = 0.5 * (abs(O.forces.f(bottom)[2]) + abs(O.forces.f(top)[2]))
print("yade threads=%d balls=%d bonds=%d steps=%d wall_s=%.4f psps=%.6g platen_force_N=%.6g bonds_after=%d"
      % (threads, len(ids), bonds_before, steps, wall, len(ids) * steps / wall, force, intact()), flush=True)
