#pragma once
// OpenGL 3.3 core entry points: Mesa's libGL exports them, so prototypes suffice.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
