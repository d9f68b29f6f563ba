shproject(1)

; SPDX-License-Identifier: Apache-2.0
; The one source of the man page: converted by scdoc at build time (docs/build.md#man-pages).

# NAME

shproject - project HDR environment maps onto spherical harmonics

# SYNOPSIS

*shproject* _INPUT_... | *--faces* _F_ [*-o* _OUT_ | *--out-dir* _DIR_] [_OPTIONS_]

# DESCRIPTION

*shproject* reads environment maps (EXR, Radiance .hdr, PFM, or any OpenImageIO format) and
writes their spherical-harmonic coefficients (9, or up to 81 with *--order*), the 4x4
irradiance matrices of Ramamoorthi and Hanrahan, or an engine profile. One input goes to
standard output or to *-o*; several inputs need *--out-dir*. Conventions (world frame, layouts,
SH basis) are those of _/usr/share/doc/probe/conventions.md_.

# OPTIONS

*-h*, *--help*
	Print the options and exit.

*--version*
	Print the version and exit.

*--faces* _F_
	Six cube faces PX,NX,PY,NY,PZ,NZ, or a pattern with %s (px nx py ny pz nz).

*-o*, *--output* _OUT_
	Output file (default: standard output), written atomically.

*--out-dir* _DIR_
	Output folder for several inputs, one file per input named after it.

*--layout* _L_
	auto, latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, angular, mirrorball.

*--latlong-convention* _C_
	gltf (three.js, Blender) or openexr (ImfEnvmap, USD, cmgen).

*--up* _AXIS_
	Up axis of the map: y (default) or z (pbrt, Mitsuba, V-Ray).

*--rotate-y* _DEG_
	Rotate the environment about +Y by DEG degrees (right-hand rule).

*--rotate* _QX,QY,QZ,QW_
	Rotate by a quaternion (after *--rotate-y*).

*--flip-x*
	Mirror x (applied last).

*--order* _N_
	Highest SH band, 0 to 8 (default 2).

*--window* _W_
	none, hann, lanczos, sinc4, auto (sinc4 with the largest ringing-free cutoff).

*--window-cutoff* _C_
	Window cutoff w > 0, or auto (with *--window sinc4*: the same as *--window auto*); default
	order + 1.

*--format* _F_
	json (default), threejs, gltf, babylon, filament, unity, glsl, hlsl.

*--glsl-prefix* _NAME_, *--hlsl-prefix* _NAME_
	With --format glsl or hlsl: prefix of the generated names, NAMEIrradiance and NAMEMr/g/b
	(default probe), so that two probes compile into one shader.

*--unity-frame* _F_
	gltf-import (UnityGLTF, default) or skybox (Unity's panoramic skybox).

*--colorspace* _NAME_
	Input colour space (an OpenColorIO name), overriding the file's.

*--working-space* _S_
	lin_rec709 (default) or ACEScg.

*--nonfinite* _MODE_
	NaN/Inf pixels: error (default), zero, clamp.

*--negative* _MODE_
	Pixels with a negative finite channel: keep (default; one warning per file with the count
	and the first position), zero (those channels set to 0) or error (exit 2).

*--clamp* _MAX_
	Clamp radiance to MAX (and +Inf under *--nonfinite clamp*).

*--extract-sun*
	Separate the sun (docs/sun.md): the coefficients written are the residual's, and the JSON
	gains a "sun" object (or "sun": null with "sunReason"). Reads the whole map into memory.
	Not with the text formats filament, glsl, hlsl.

*--sun-threshold* _K_
	Sun region: luminance at least K times the map's mean luminance (default 100).

*--sun-max-radius* _DEG_
	Largest angular radius of a sun, degrees (default 5, at most 45).

*--sun-min-share* _S_
	Smallest share of the map's luminous flux a sun carries (default 0.1).

*--max-pixels* _N_
	Refuse inputs that decode to more pixels than N (default 2^30, per image).

*--channels* _LAYER_|part:_N_
	EXR layer name or part index (default: the first RGB(A) set).

*--threads* _N_
	Worker threads, 0 (all cores, default) to 1024.

*-q*, *--quiet*
	Only print errors.

*--json-errors*
	Errors as JSON objects on standard error, one per line.

# EXIT STATUS

*0* success; *1* usage error; *2* unreadable or invalid input; *3* a feature this build or
installation lacks (a plugin not found); *4* an output that cannot be written (nothing is left
behind).

# EXAMPLES

```
shproject sky.exr -o sky.json
shproject studio_vcross.exr --format threejs
shproject probe.hdr --layout angular --rotate-y 180 --format filament
shproject *.exr --out-dir sh/
shproject env.exr | irradiance --sh - -o irr.exr
```

# FILES

_LIBDIR/probe/probe_exr.so_, _probe_oiio.so_, _probe_ocio.so_, _probe_tbb.so_
	Plugins loaded on demand, found relative to the executable (../lib/probe).

_/usr/share/doc/probe/shproject.md_
	The full description of the command line and its outputs.

# ENVIRONMENT

*PROBE_PLUGIN_PATH*
	Colon-separated folders (or .so files) searched for plugins first.

*OCIO*
	The OpenColorIO configuration used for colour conversions.

# SEE ALSO

*irradiance*(1), *shadowbake*(1), *probeview*(1)
