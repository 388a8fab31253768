// Writes the visible surface's view depth and object number (index + 1; 0 is the background),
// and with WRITE_NORMAL its unit normal in view space after the two-sided flip, as 0.5 + 0.5·N.

in float vViewDepth;
#ifdef WRITE_NORMAL
#ifdef FACE_NORMAL
flat in vec3 vNormal; // view space
#else
in vec3 vNormal; // view space
#endif
#endif

uniform int uObject;

layout(location = 0) out float outViewDepth;
layout(location = 1) out int outObject;
#ifdef WRITE_NORMAL
layout(location = 2) out vec4 outNormal;
#endif

void main() {
    outViewDepth = vViewDepth;
    outObject = uObject;
#ifdef WRITE_NORMAL
    vec3 N = normalize(vNormal);
    if (!gl_FrontFacing) N = -N;
    // 0.5 + 0.5·N into a 16-bit unorm target: GL's conversion is the format's ⌊65535·x + ½⌋.
    outNormal = vec4(0.5 + 0.5 * N, 0.0);
#endif
}
