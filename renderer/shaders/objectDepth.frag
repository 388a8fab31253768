// Writes the visible surface's view depth and object number (index + 1; 0 is the background).

in float vViewDepth;

uniform int uObject;

layout(location = 0) out float outViewDepth;
layout(location = 1) out int outObject;

void main() {
    outViewDepth = vViewDepth;
    outObject = uObject;
}
