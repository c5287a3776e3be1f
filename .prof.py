import time, numpy as np, os
import worlds
from sim.render import MujocoRenderer
from sim.camera import PanoramaCamera
w = worlds.load_world("lab")
r = MujocoRenderer(w, PanoramaCamera(), gl="osmesa")
r.panorama(3.65, 2.0, 0.0)
mj = r._mujoco
n=60
t=time.perf_counter()
for k in range(n): r._renderer.update_scene(r.data, camera=r._cam)
t1=time.perf_counter()
for k in range(n): r._renderer.render(out=r._out[0])
t2=time.perf_counter()
print('update_scene ms', (t1-t)/n*1e3, 'render ms', (t2-t1)/n*1e3, 'LP', os.environ.get('LP_NUM_THREADS'))
print(mj.__version__, r.model.vis.quality.offsamples, r.model.ngeom)
