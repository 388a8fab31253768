// The single-sample object and depth pass for toon outlines: position and view depth only.

layout(location = 0) in vec3 aPosition;

uniform mat4 uModelFromEye;
uniform mat4 uViewProjection;
uniform vec3 uViewDirection; // world, unit: view depth = (P − eye)·forward

out float vViewDepth;

void main() {
    vec4 world = uModelFromEye * vec4(aPosition, 1.0);
    vViewDepth = dot(world.xyz, uViewDirection);
    gl_Position = uViewProjection * world;
}
