shadowbake(1)

; SPDX-License-Identifier: Apache-2.0
; The one source of the man page: converted by scdoc at build time (docs/build.md#man-pages).

# NAME

shadowbake - light-space shadow maps for glTF 2.0 scenes

# SYNOPSIS

*shadowbake* _SCENE.gltf_|_SCENE.glb_ *-o* _OUT_PREFIX_ [_OPTIONS_]

# DESCRIPTION

*shadowbake* renders one float EXR depth map per light (six for point lights, one per cascade
with *--camera*) of the KHR\_lights\_punctual lights of a glTF scene, or of a light given on the
command line, and a JSON sidecar with every matrix and the recommended biases. All files are
written as temporaries and renamed together at the end.

# OPTIONS

*-h*, *--help*
	Print the options and exit.

*--version*
	Print the version and exit.

*-o*, *--output* _OUT_PREFIX_
	Output prefix: OUT\_PREFIX.json and OUT\_PREFIX\_<light>\_n<node>[\_f<face>|\_c<cascade>].exr.

*--light* _NAME_|_INDEX_|all
	Scene light to bake (default all).

*--size* _N_
	Map size, N x N per map, face and cascade (default 2048).

*--scene* _N_
	glTF scene index (default: the file's default scene).

*--sun* _DX,DY,DZ_
	A directional light travelling along DX,DY,DZ.

*--sun-to* _DX,DY,DZ_
	A directional light; DX,DY,DZ points toward the sun.

*--sun-from* _SKY.json_
	The sun of shproject --extract-sun's JSON as a directional light, with its colour and
	intensity. A document without a sun, or a bad one, exits 2.

*--spot* _X,Y,Z:DX,DY,DZ:OUTER_DEG_
	A spot light.

*--point* _X,Y,Z_
	A point light.

*--intensity* _I_
	Intensity of the command-line light (default 1; with *--sun-from* the sun's).

*--color* _R,G,B_
	Colour of the command-line light (default 1,1,1; with *--sun-from* the sun's).

*--camera* _NAME_|_INDEX_
	glTF camera for cascades.

*--cascades* _N_
	Number of cascades (needs *--camera*).

*--split-lambda* _L_
	Practical split weight, 0 uniform to 1 logarithmic (default 0.5).

*--aspect* _A_
	Aspect ratio for cameras without aspectRatio (default 1.777).

*--cull* _MODE_
	Face culling: none (default), back, front.

*--blend* _MODE_
	alphaMode BLEND: opaque (default) casts, skip does not.

*--moments* _MODE_
	Extra moment channels: none (default), vsm, esm.

*--compression* _CODEC_
	OpenEXR compression of the maps, one that keeps depth bit for bit: none, rle, zips, zip
	(default), piz, b44, b44a, dwaa, dwab. pxr24 is lossy on float depth and refused.

*--moments-blur* _T_
	VSM Gaussian sigma in texels (default 1).

*--esm-exponent* _C_
	ESM exponent, at most 88 (default 80).

*--planar* _A,B,C,D_
	A plane for planar projection-shadow matrices.

*--depfile* _FILE_
	Write a depfile for make and Ninja: the JSON sidecar depends on the scene and every buffer
	and image it reads. A name no depfile spelling can give both tools is refused.

*--max-pixels* _N_
	Refuse inputs that decode to more pixels than N: all the textures together (default 2^28).

*--confine* _DIR_
	Read buffers and images only from inside directory DIR.

*--manifest* _FILE_
	Write the JSON sidecar to FILE (in the folder of OUT\_PREFIX) instead of OUT\_PREFIX.json.

*--print-outputs*
	List the files a run would write, one per line, and exit without rendering.

*--threads* _N_
	Worker threads, 0 (all cores, default) to 1024.

*-q*, *--quiet*
	Only print errors.

*--json-errors*
	Errors as JSON objects on standard error, one per line.

# EXIT STATUS

*0* success; *1* usage error (conflicting lights, malformed light or plane, an output name a
depfile cannot spell); *2* unreadable or invalid input (including a buffer or image name a
depfile cannot spell); *3* a feature this build or installation lacks; *4* an output that
cannot be written (nothing is left behind).

# EXAMPLES

```
shadowbake scene.gltf -o shadows/scene --size 1024
shadowbake scene.gltf -o sun --sun 0.3,-1,0.2 --moments vsm
shadowbake scene.gltf -o out --camera 0 --cascades 4
shadowbake scene.gltf -o out --print-outputs
```

# FILES

_LIBDIR/probe/probe_exr.so_, _probe_tbb.so_
	Plugins loaded on demand, found relative to the executable (../lib/probe).

_/usr/share/doc/probe/shadowbake.md_
	The full description: light fitting, matrices, the JSON sidecar and the bias formula.

# ENVIRONMENT

*PROBE_PLUGIN_PATH*
	Colon-separated folders (or .so files) searched for plugins first.

# SEE ALSO

*shproject*(1), *irradiance*(1), *probeview*(1)
