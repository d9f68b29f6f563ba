probediff(1)

; SPDX-License-Identifier: Apache-2.0
; The one source of the man page: converted by scdoc at build time (docs/build.md#man-pages).

# NAME

probediff - compare two outputs of probe's tools within tolerances

# SYNOPSIS

*probediff* _A_ _B_ [_OPTIONS_]

# DESCRIPTION

*probediff* compares two outputs of the same kind, SH coefficients from *shproject*(1), an
environment or irradiance map, a prefiltered cube mip chain from *specular*(1) (KTX2), or a
set of shadow maps from *shadowbake*(1), in terms a person
can judge: irradiance over the whole sphere, relative error weighted by solid angle, the share
of shadow texels whose depth agrees. B is the reference. The kind of each file is detected from
its content.

# OPTIONS

*-h*, *--help*
	Print the options and exit.

*--version*
	Print the version and exit.

*--tol* _T_
	Relative tolerance of every relative metric (default: that of *--tol-e*, 1e-6 for matrices).

*--tol-e* _T_
	Irradiance/radiance: maximum relative difference (default 1e-3).

*--tol-depth* _D_
	Shadow maps: depth tolerance in world units (default: each map's bias.constant).

*--min-agree* _S_
	Shadow maps: least share of texels that agree (default 0.999).

*--percentile* _P_
	Maps: the reported percentile of the relative error (default 0.99).

*--resample*
	Maps of different layouts or sizes: compare B resampled at the texels of A.

*--json*
	The whole report as one JSON document on standard output.

*-q*, *--quiet*
	Only print errors.

*--json-errors*
	Errors as JSON objects on standard error, one per line.

# EXIT STATUS

*0* A agrees with B within the tolerances; *5* they differ; *1* usage error; *2* unreadable
input or files that cannot be compared; *3* a feature this build or installation lacks.

# EXAMPLES

```
probediff new/sky.json ref/sky.json
probediff irr.exr ref_irr.exr --tol-e 1e-2 --json
probediff sky.ktx2 ref/sky.ktx2
probediff sun.json ref/sun.json --min-agree 0.99
```

# FILES

_/usr/share/doc/probe/probediff.md_
	The full description of the kinds, metrics and verdicts.

# SEE ALSO

*shproject*(1), *irradiance*(1), *specular*(1), *shadowbake*(1)
