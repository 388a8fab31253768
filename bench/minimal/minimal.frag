#version 450 core
// The baseline's fragment shader: one ambient and one point light, Phong specular, hard-coded.
in vec3 vPosition;
in vec3 vNormal;
uniform vec3 uEye;
uniform vec3 uLight;
uniform vec3 uKd;
uniform vec3 uKs;
uniform float uShininess;
uniform vec3 uAmbient;
out vec4 fragColor;
void main() {
    vec3 N = normalize(vNormal);
    if (!gl_FrontFacing) N = -N;
    vec3 L = normalize(uLight - vPosition);
    vec3 V = normalize(uEye - vPosition);
    float nl = dot(N, L);
    vec3 c = uKd * uAmbient;
    if (nl > 0.0) {
        vec3 R = 2.0 * nl * N - L;
        c += uKd * nl + uKs * pow(max(dot(R, V), 0.0), uShininess);
    }
    fragColor = vec4(clamp(c, 0.0, 1.0), 1.0);
}
