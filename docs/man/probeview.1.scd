probeview(1)

; SPDX-License-Identifier: Apache-2.0
; The one source of the man page: converted by scdoc at build time (docs/build.md#man-pages).

# NAME

probeview - render and cross-check probe's outputs with OpenGL (OSMesa)

# SYNOPSIS

*probeview* _SCENE.gltf_ *--sh* _SH.json_ [*--shadows* _OUT_PREFIX.json_] *-o* _VIEW.png_|_VIEW.exr_ [_OPTIONS_]

*probeview* *--sheet* _ENV_ *--sh* _SH.json_ [*--exact* _EXACT.exr_] *-o* _SHEET.png_

*probeview* *--light-depth* _OUT_PREFIX.json_ _SCENE.gltf_ *-o* _DIR_

*probeview* *--specular* _CUBE.ktx2_ *--lut* _LUT.exr_ [*--sh* _SH.json_] *-o* _SPHERES.png_

*probeview* _SCENE.gltf_ *--sh* _SH.json_ *--specular* _CUBE.ktx2_ *--lut* _LUT.exr_ *-o* _VIEW.png_ [_OPTIONS_]

# DESCRIPTION

*probeview* renders a glTF scene lit by SH irradiance and shadow maps the way an engine would,
with the GLSL installed in _/usr/share/probe/shaders_, makes comparison sheets of an environment
(SH against exact irradiance; with a sun in the SH document, SH alone, SH + sun and exact),
renders every light view of a shadowbake sidecar, and shades metallic-roughness spheres or a
scene's materials with split-sum image-based lighting from specular's radiance cube and BRDF
table.

# OPTIONS

*-h*, *--help*
	Print the options and exit.

*--version*
	Print the version and exit.

*--sh* _JSON_
	shproject JSON (its matrices).

*--shadows* _JSON_
	shadowbake's OUT\_PREFIX.json (lights and maps).

*--filter* _F_
	Shadow filter: hard, pcf3 (default), pcf5, poisson.

*--camera* _NAME_|_INDEX_|auto
	Camera (default: the glTF's first camera, else auto-framed).

*--view-from* _X,Y,Z_
	Direction of the auto-framed camera from the scene centre (default 1,0.8,1.4).

*--crease* _DEG_
	Smooth normals across edges below this angle in degrees (0 = flat; default 40).

*--size* _WxH_
	Image size (default 1280x720).

*--ev* _EV_
	PNG exposure: values are multiplied by 2^EV before the tone map.

*--sheet* _ENV_
	Make a comparison sheet of this environment map.

*--exact* _EXR_
	With *--sheet*: the exact irradiance map (irradiance --method exact).

*--no-exact*
	With *--sheet* and no *--exact*: do not compute the exact irradiance.

*--negative* _MODE_
	With *--sheet*: pixels of the environment with a negative finite channel: keep (default;
	one warning), zero (those channels set to 0) or error (exit 2).

*--panel* _N_
	With *--sheet* or *--specular*: sphere panel size in pixels (default 256).

*--specular* _KTX2_
	Split-sum IBL from this prefiltered radiance cube (specular's KTX2, level k of N at roughness
	k/(N-1)): a sheet of spheres (roughness 0..1 across, metallic 0 and 1), or with a scene its
	metallic-roughness materials.

*--lut* _EXR_
	With *--specular*: the BRDF table (specular --lut, kind ggx).

*--light-depth* _JSON_
	Render every light view of this shadowbake JSON into the folder *-o*.

*-o*, *--output* _OUT_
	Output .png (tone-mapped), .exr (linear) or - (the PNG on standard output); a folder for
	*--light-depth*.

*--gl-info*
	Print the OpenGL version and renderer and exit.

*-q*, *--quiet*
	Only print errors.

*--json-errors*
	Errors as JSON objects on standard error, one per line.

# EXIT STATUS

*0* success; *1* usage error; *2* unreadable or invalid input; *3* no OSMesa core context at
run time; *4* an output that cannot be written.

# EXAMPLES

```
probeview scene.gltf --sh sky.json --shadows sun.json --filter pcf3 --ev -2.5 -o view.png
probeview --sheet sky.exr --sh sky.json --exact exact.exr -o sheet.png
probeview --light-depth sun.json scene.gltf -o gl_depth/
probeview --specular sky.ktx2 --lut lut.exr --sh sky.json -o spheres.png
```

# FILES

_/usr/share/probe/shaders/_
	The GLSL probeview uses (embedded in the executable), offered to engines.

_/usr/share/doc/probe/probeview.md_
	The full description of the renderer and its checks.

# SEE ALSO

*shproject*(1), *irradiance*(1), *shadowbake*(1), *specular*(1)
