/* Several frames: the same lit sphere (glBegin strips drawn by hand, smooth
 * normals) with a point light moving around it; frame N has the light at
 * angle N * 90 degrees. Three frames. */
#include "legacy.h"
#include <math.h>

#define PI 3.14159265358979323846

#define FRAMES 3

static void sphere(int slices, int stacks) {
    int i, j;
    for (i = 0; i < stacks; i++) {
        double a0 = PI * (-0.5 + (double)i / stacks);
        double a1 = PI * (-0.5 + (double)(i + 1) / stacks);
        glBegin(GL_QUAD_STRIP);
        for (j = 0; j <= slices; j++) {
            double b = 2.0 * PI * j / slices;
            float x0 = (float)(cos(a0) * cos(b)), y0 = (float)sin(a0), z0 = (float)(cos(a0) * sin(b));
            float x1 = (float)(cos(a1) * cos(b)), y1 = (float)sin(a1), z1 = (float)(cos(a1) * sin(b));
            glNormal3f(x1, y1, z1);
            glVertex3f(x1, y1, z1);
            glNormal3f(x0, y0, z0);
            glVertex3f(x0, y0, z0);
        }
        glEnd();
    }
}

int main(void) {
    static const GLfloat red[] = {0.9f, 0.2f, 0.1f, 1.0f};
    int frame;
    legacy_open();
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glMaterialfv(GL_FRONT, GL_AMBIENT_AND_DIFFUSE, red);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(45.0, (double)WIDTH / HEIGHT, 1.0, 10.0);
    glMatrixMode(GL_MODELVIEW);
    for (frame = 0; frame < FRAMES; frame++) {
        double angle = frame * PI / 2.0;
        GLfloat pos[4];
        pos[0] = (GLfloat)(3.0 * cos(angle));
        pos[1] = 1.0f;
        pos[2] = (GLfloat)(3.0 * sin(angle));
        pos[3] = 1.0f;
        glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glLoadIdentity();
        gluLookAt(0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        glLightfv(GL_LIGHT0, GL_POSITION, pos);
        sphere(16, 10);
        legacy_swap();
    }
    legacy_close();
    return 0;
}
