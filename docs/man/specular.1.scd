specular(1)

; SPDX-License-Identifier: Apache-2.0
; The one source of the man page: converted by scdoc at build time (docs/build.md#man-pages).

# NAME

specular - GGX-prefiltered radiance cubes and BRDF lookup tables for image-based lighting

# SYNOPSIS

*specular* _INPUT_... | *--faces* _F_ (*-o* _PATTERN_ | *-o* _NAME.ktx2_ | *--out-dir* _DIR_) [_OPTIONS_]

*specular* _INPUT_ *--format* gltf *-o* _DIR/_ | *--inject* _SCENE.gltf_ *-o* _OUT.gltf_ | *--format* babylon-env *-o* _NAME.env_

*specular* *--lut* _FILE.exr_|_FILE.png_ [*--lut-size* _N_] [*--lut-kind* _K_]

# DESCRIPTION

*specular* reads an environment map (the inputs, layouts and conventions of *shproject*(1)) and
writes the specular half of split-sum image-based lighting: a cube mip chain in GL face order
whose level k of N holds the source prefiltered with the GGX lobe of perceptual roughness
r = k/(N-1), alpha = r^2 (level 0 is the source box-filtered to the cube). With *--lut* it writes
the BRDF lookup table instead and needs no map. A JSON summary of what was written goes to
standard output.

# OPTIONS

*-h*, *--help*
	Print the options and exit.

*--version*
	Print the version and exit.

*--faces* _F_
	Six cube faces PX,NX,PY,NY,PZ,NZ, or a pattern with %s (px nx py ny pz nz).

*-o*, *--output* _PATTERN_|_NAME.ktx2_
	EXR per level and face, with %l (level) and %f (face: px nx py ny pz nz) in the name; or one
	KTX2 cube with every level when the name ends in .ktx2.

*--out-dir* _DIR_
	Output folder for several inputs (STEM_%l_%f.exr each).

*--size* _S_
	Face size of level 0, a power of two (default 256).

*--levels* _N_
	Mip levels (default: down to a 16x16 level).

*--pixel-format* _F_
	KTX2 texels: rgba16f (default), rgba32f or b10g11r11.

*--format* _F_
	exr, ktx2, gltf (*-o* _DIR/_: RGBD PNGs per level and face and _ibl.gltf_ with the
	EXT_lights_image_based light) or babylon-env (*-o* _NAME.env_); default from the *-o* name.

*--inject* _SCENE.gltf_
	Merge the EXT_lights_image_based light into this glTF scene, written to *-o* _OUT.gltf_
	with the images beside it.

*--level-roughness* _R_
	linear (default: r = k/(N-1)) or babylon (Babylon.js's mip alphas, every level down to 1x1).

*--lut* _FILE_
	Write the BRDF lookup table to this EXR or 16-bit PNG (no input map; charlie is EXR only).

*--lut-size* _N_
	Lookup table size (default 128).

*--lut-kind* _K_
	ggx (default, Karis' scale and bias), ggx-multiscatter (Filament's DFG terms), charlie (sheen).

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

*0* success; *1* usage error (a size that is not a power of two, too many levels); *2*
unreadable or invalid input; *3* a feature this build or installation lacks (a plugin not
found); *4* an output that cannot be written (nothing is left behind).

# EXAMPLES

```
specular sky.exr -o sky.ktx2
specular sky.exr --size 128 --levels 6 -o sky_%l_%f.exr
specular *.hdr --out-dir ibl/
specular sky.exr --format gltf -o ibl/
specular sky.exr --inject scene.gltf -o lit/scene.gltf
specular sky.exr --format babylon-env -o sky.env
specular --lut dfg.exr --lut-kind ggx-multiscatter
```

# FILES

_LIBDIR/probe/probe_exr.so_, _probe_oiio.so_, _probe_ocio.so_, _probe_tbb.so_
	Plugins loaded on demand, found relative to the executable (../lib/probe).

_/usr/share/doc/probe/specular.md_
	The definitions, the quadrature and its error bounds, the output formats.

# ENVIRONMENT

*PROBE_PLUGIN_PATH*
	Colon-separated folders (or .so files) searched for plugins first.

*OCIO*
	The OpenColorIO configuration used for colour conversions.

# SEE ALSO

*shproject*(1), *irradiance*(1), *probediff*(1)
