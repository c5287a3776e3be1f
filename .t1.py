import time, worlds, sys
from sim.survey import survey
from sim.camera import PanoramaCamera
from sim.landscape import open_landscape
if __name__ == "__main__":
    w = worlds.load_world(sys.argv[2])
    t = time.perf_counter()
    survey(w, "/tmp/lab_part.h5", regions=None, workers=int(sys.argv[1]), camera=PanoramaCamera(), gl="osmesa")
    print("wall", time.perf_counter() - t)
    with open_landscape("/tmp/lab_part.h5") as L:
        print(len(L), L.panoramas.shape, L.metadata["gl"], L.lattice().xy[:2])
