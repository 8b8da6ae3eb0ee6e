# ESyS-Particle on rockcreep's bonded specimen (scripts/bench_peers.sh): the same balls, the same bonded pairs,
# the same time step, damping and platen speed, N timed steps after a warm-up. ESyS runs one master and W
# worker processes under MPI:
#   mpirun -np $((W+1)) esysparticle scripts/peers/esys_ucs.py DIR W [STEPS [WARMUP]]
# DIR holds what benchmarks/peers_rockcreep wrote: specimen.csv, bonds.csv, setup.json. Prints one line:
#   esys threads=W balls=B bonds=K steps=N wall_s=S psps=P platen_force_N=F bonds_after=K2
# (threads = worker processes; the master only coordinates.)
#
# Model: RotSphere particles; the bonded pairs get BrittleBeamPrms, ESyS's cemented beam (normal and shear
# force, bending and twisting moment, Mohr-Coulomb failure; Wang et al. 2006), the closest ESyS has to
# PFC's parallel bond; every other touching pair gets FrictionPrms (linear, Coulomb), excluded where bonded.
# ESyS scales a beam's stiffness with the pair: kn = pi E (d/2)^2/d, ks = pi G (d/2)^2/d (d the initial centre
# distance), so E = E* + Ebar* and G = E/kappa* (a "Poisson's ratio" of kappa*/2 - 1) give the sum of
# rockcreep's contact and bond springs for equal radii. The beam's rest length is R1 + R2 (ESyS's
# ARotBondedInteraction), not the initial distance: a pair bonded across a gap starts in tension, one that
# overlaps in compression, as in any ESyS model bonded with a ConnectionFinder tolerance.
# Platens: planar walls with linear elastic ball contacts (NRotElasticWallPrms, frictionless: ESyS has no
# frictional planar wall), normalK = E* (ESyS makes it pi R E*, rockcreep's ball-wall kn), moved before every
# step by moveWallBy. Damping: LocalDampingPrms and RotLocalDampingPrms are Cundall's local damping with
# alpha = rockcreep's.
import csv
import json
import math
import os
import sys
import time



def _abort(kind, value, tb):
    # An error in this (master) script would leave the workers waiting for it: end every process.
    import traceback
    traceback.print_exception(kind, value, tb)
    sys.stderr.flush()
    os._exit(1)


sys.excepthook = _abort

from esys.lsm import (BrittleBeamPrms, FrictionPrms, InteractionScalarFieldSaverPrms, LocalDampingPrms, LsmMpi,
                      NRotElasticWallPrms, RotLocalDampingPrms, RotSphere, Runnable)
from esys.lsm.geometry import TaggedIdConnection
from esys.lsm.util import BoundingBox, Vec3

folder = sys.argv[1]
workers = int(sys.argv[2])
setup = json.load(open(os.path.join(folder, "setup.json")))
balls = [(float(r["x_m"]), float(r["y_m"]), float(r["z_m"]), float(r["radius_m"]))
         for r in csv.DictReader(open(os.path.join(folder, "specimen.csv")))]
bonds = [(int(r["i"]), int(r["j"])) for r in csv.DictReader(open(os.path.join(folder, "bonds.csv")))]
steps = int(sys.argv[3]) if len(sys.argv) > 3 else int(setup["steps"])
warmup = max(1, int(sys.argv[4]) if len(sys.argv) > 4 else int(setup["warmup"]))
total = warmup + steps

E, kappa = setup["contact_modulus_Pa"], setup["contact_kratio"]
Eb = setup["bond_modulus_Pa"]
rho = setup["density_kg_m3"] * setup["density_scale"]
R, zb, zt = setup["specimen_radius_m"], setup["platen_bottom_z_m"], setup["platen_top_z_m"]
rmax = max(b[3] for b in balls)

# Workers split the specimen along its axis (z).
sim = LsmMpi(numWorkerProcesses=workers, mpiDimList=[1, 1, workers])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5 * rmax,
                        verletDist=0.2 * setup["radius_min_m"])  # rockcreep's skin
sim.setNumTimeSteps(total)
sim.setTimeStepSize(setup["timestep_s"])
pad = 0.2 * (zt - zb)
sim.setSpatialDomain(BoundingBox(Vec3(-R - pad, -R - pad, zb - pad), Vec3(R + pad, R + pad, zt + pad)))

for k, (x, y, z, r) in enumerate(balls):
    sim.createParticle(RotSphere(id=k, posn=Vec3(x, y, z), radius=r, mass=rho * 4.0 / 3.0 * math.pi * r ** 3))
sim.createConnections([TaggedIdConnection(i, j, 1) for (i, j) in bonds])

sim.createWall(name="bottom", posn=Vec3(0, 0, zb), normal=Vec3(0, 0, 1))
sim.createWall(name="top", posn=Vec3(0, 0, zt), normal=Vec3(0, 0, -1))

Ebeam = E + Eb
sim.createInteractionGroup(BrittleBeamPrms(name="bonds", youngsModulus=Ebeam, poissonsRatio=kappa / 2.0 - 1.0,
                                           cohesion=setup["bond_shear_strength_Pa"],
                                           tanAngle=math.tan(setup["bond_friction_angle_rad"]), tag=1,
                                           meanR_scaling=True))
sim.createInteractionGroup(FrictionPrms(name="friction", youngsModulus=E, poissonsRatio=kappa / 2.0 - 1.0,
                                        dynamicMu=setup["friction"], staticMu=setup["friction"],
                                        rigid=False, meanR_scaling=True))
sim.createExclusion(interactionName1="bonds", interactionName2="friction")
kwall = E  # ESyS's CElasticWallInteraction multiplies it by pi R: kn = pi R E*, rockcreep's ball-wall kn
for w in ("bottom", "top"):
    sim.createInteractionGroup(NRotElasticWallPrms(name=w + "_repel", wallName=w, normalK=kwall))
sim.createInteractionGroup(LocalDampingPrms(name="damping", viscosity=setup["local_damping"]))
sim.createInteractionGroup(RotLocalDampingPrms(name="rot_damping", viscosity=setup["local_damping"]))

count_file = os.path.join(folder, "esys_bonds_w%d.dat" % workers)
if os.path.exists(count_file):
    os.remove(count_file)  # the saver appends
sim.createFieldSaver(InteractionScalarFieldSaverPrms(interactionName="bonds", fieldName="count",
                                                     fileName=count_file, fileFormat="SUM", beginTimeStep=0,
                                                     endTimeStep=total, timeStepIncr=total))

dz = setup["platen_speed_m_s"] * setup["timestep_s"]


class Platens(Runnable):
    """Moves both platens before every step."""

    def __init__(self):
        Runnable.__init__(self)

    def run(self):
        sim.moveWallBy("bottom", Vec3(0, 0, dz))
        sim.moveWallBy("top", Vec3(0, 0, -dz))


class Clock(Runnable):
    """After every step: stamps the wall clock when the warm-up ends and when the last step ends, and reads
    the platen forces then (they cannot be read once run() has returned: the workers have stopped)."""

    def __init__(self):
        Runnable.__init__(self)
        self.done = 0
        self.start = self.end = None
        self.force = 0.0

    def run(self):
        self.done += 1
        if self.done == warmup:
            self.start = time.time()
        elif self.done == total:
            self.end = time.time()
            self.force = 0.5 * (abs(sim.getWallForce("bottom")[2]) + abs(sim.getWallForce("top")[2]))


platens, clock = Platens(), Clock()
sim.addPreTimeStepRunnable(platens)
sim.addPostTimeStepRunnable(clock)
sim.run()
wall = clock.end - clock.start
force = clock.force
counts = [float(line.split()[0]) for line in open(count_file) if line.strip()]
print("esys threads=%d balls=%d bonds=%d steps=%d wall_s=%.4f psps=%.6g platen_force_N=%.6g bonds_after=%d"
      % (workers, len(balls), len(bonds), steps, wall, len(balls) * steps / wall, force,
         int(counts[-1]) if counts else -1), flush=True)
