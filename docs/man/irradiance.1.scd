irradiance(1)

; SPDX-License-Identifier: Apache-2.0
; The one source of the man page: converted by scdoc at build time (docs/build.md#man-pages).

# NAME

irradiance - irradiance environment maps from SH coefficients or by exact convolution

# SYNOPSIS

*irradiance* _INPUT_ | *--sh* _JSON_ *-o* _OUT.exr_ [_OPTIONS_]

*irradiance* _INPUT_ *--compare* [*--report* _JSON_] [_OPTIONS_]

*irradiance* *--compare* _A.exr_ _B.exr_ [*--report* _JSON_]

# DESCRIPTION

*irradiance* writes, for every output texel of direction n, the irradiance E(n) of a surface
whose normal is n. *--method sh* (default) evaluates the SH approximation of an environment
map or of *shproject*(1)'s JSON; *--method exact* sums the cosine integral over every input
texel. *--compare* measures one against the other, or two irradiance maps against each other.

# OPTIONS

*-h*, *--help*
	Print the options and exit.

*--version*
	Print the version and exit.

*-o*, *--output* _OUT.exr_
	Output EXR (with *--layout faces*: a name containing %s).

*--sh* _JSON_
	shproject JSON coefficients instead of INPUT (- = standard input). A document of
	*shproject --extract-sun* adds its sun as a disc to the residual's SH irradiance.

*--at* _X,Y,Z_
	Print E at this world direction (repeatable) as JSON on standard output, or in *-o*
	_OUT.json_, instead of writing a map; the same value the map holds at a texel with that
	centre direction.

*--radiance*
	With *--at* and the sh method: also the SH radiance at each direction.

*--extract-sun*
	Sh method (and *--compare*): the residual's SH of INPUT plus its sun as a uniform disc
	(docs/sun.md).

*--sun-threshold* _K_
	Sun region: luminance at least K times the map's mean luminance (default 100).

*--sun-max-radius* _DEG_
	Largest angular radius of a sun, degrees (default 5, at most 45).

*--sun-min-share* _S_
	Smallest share of the map's luminous flux a sun carries (default 0.1).

*--method* _M_
	sh (default) or exact.

*--layout* _L_
	Output layout: latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, faces, angular,
	mirrorball.

*--latlong-convention* _C_
	Output lat-long convention: gltf (default) or openexr.

*--input-layout* _L_
	Input layout (default auto: file attributes, then aspect ratio).

*--input-latlong-convention* _C_
	Input lat-long convention (gltf or openexr).

*--size* _WxH_
	Output size (default 128x64 lat-long).

*--face* _N_
	Output cube face size (default 32).

*--order* _N_
	SH order of the sh method (default 2, or that of *--sh*).

*--window* _W_
	SH window: none (default), hann, lanczos, sinc4, auto.

*--window-cutoff* _C_
	Window cutoff w > 0, or auto (with *--window sinc4*: the same as *--window auto*); default
	order + 1.

*--normalize* _N_
	E (default: a white furnace gives pi) or E/pi.

*--prefilter* _N_
	Exact method: downsample the input by N, bright texels kept.

*--compare*
	The SH map against the exact one (or two given irradiance EXRs A B): a table on standard
	output.

*--report* _JSON_
	With *--compare*: write the comparison as JSON.

*--nonfinite* _MODE_
	NaN/Inf pixels: error (default) or zero.

*--negative* _MODE_
	Pixels with a negative finite channel: keep (default; one warning per file with the count
	and the first position), zero (those channels set to 0) or error (exit 2).

*--max-pixels* _N_
	Refuse inputs that decode to more pixels than N (default 2^30, per image).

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
irradiance sky.exr -o irr.exr
irradiance --sh sky.json --layout hcross --face 32 -o irr_cross.exr
irradiance sky.exr --method exact --size 128x64 -o exact.exr
irradiance sky.exr --compare --report report.json
```

# FILES

_LIBDIR/probe/probe_exr.so_, _probe_oiio.so_, _probe_ocio.so_, _probe_tbb.so_
	Plugins loaded on demand, found relative to the executable (../lib/probe).

_/usr/share/doc/probe/irradiance.md_
	The full description of the command line, the methods and the error report.

# ENVIRONMENT

*PROBE_PLUGIN_PATH*
	Colon-separated folders (or .so files) searched for plugins first.

# SEE ALSO

*shproject*(1), *shadowbake*(1), *probeview*(1)
