import sys, time, numpy as np, cv2
import worlds
from sim.render import MujocoRenderer
from sim.camera import PanoramaCamera
w = worlds.load_world("lab")
with MujocoRenderer(w, PanoramaCamera(), gl=sys.argv[1]) as r:
    print(r.gl)
    p = r.panorama(3.65, 2.0, 0.0)
    t = time.perf_counter()
    for k in range(30): r.panorama(3.65, 2.0 + 0.01*k, 0.0)
    print('pano/s', 30/(time.perf_counter()-t))
    cv2.imwrite('/tmp/pano.png', np.vstack([p, r.panorama(3.65, 2.0, 90.0)]))
