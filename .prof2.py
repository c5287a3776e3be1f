import time, numpy as np, os, sys
os.environ['MUJOCO_GL']='osmesa'
import mujoco
n_geoms=int(sys.argv[1]); tex=sys.argv[2]=='tex'
geoms="".join(f'<geom type="box" size="0.05 0.05 0.05" pos="{np.cos(k)*2:.3f} {np.sin(k)*2:.3f} {k%7*0.3:.2f}" rgba="{k%5/5} 0.5 0.5 1" contype="0" conaffinity="0"/>' for k in range(n_geoms))
xml=f'''<mujoco><visual><headlight active="0"/><global offwidth="128" offheight="128"/><quality shadowsize="0" offsamples="0"/></visual>
<asset><texture name="t" type="2d" builtin="checker" width="128" height="128" rgb1="1 1 1" rgb2="0 0 0"/><material name="m" texture="t" texrepeat="1 1" texuniform="true"/></asset>
<worldbody><light pos="0 0 3" cutoff="180"/><geom type="box" size="5 5 0.1" pos="0 0 -1" {'material="m"' if tex else ''}/>{geoms}<camera name="c" pos="0 0 0.5" fovy="90"/></worldbody></mujoco>'''
m=mujoco.MjModel.from_xml_string(xml); d=mujoco.MjData(m); mujoco.mj_forward(m,d)
r=mujoco.Renderer(m,128,128); out=np.empty((128,128,3),np.uint8)
r.update_scene(d,camera=0); r.render(out=out)
t=time.perf_counter()
for k in range(100): r.update_scene(d,camera=0); r.render(out=out)
print(n_geoms, tex, 'ms/face', (time.perf_counter()-t)/100*1e3)
r.close()
