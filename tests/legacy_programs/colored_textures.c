/* Textured quad strips with glColor per vertex, as legacy programs draw them: the
 * texture under GL_MODULATE multiplies the interpolated color, lit (glColorMaterial
 * GL_AMBIENT_AND_DIFFUSE, smooth) and unlit (flat, glColor3f of colors that are not
 * multiples of 1/255); a third strip under GL_DECAL over per-vertex colors. */
#include "legacy.h"

static GLubyte checker[8 * 8 * 4];

static void strip(float x, float y, int unsigned_bytes) {
    int i;
    glBegin(GL_QUAD_STRIP);
    glNormal3f(0.0f, 0.0f, 1.0f);
    for (i = 0; i <= 4; i++) {
        float s = (float)i / 4.0f;
        if (unsigned_bytes)
            glColor3ub((GLubyte)(255 - 50 * i), (GLubyte)(40 + 50 * i), (GLubyte)(120 + 30 * i));
        else
            glColor3f(0.3f + 0.13f * i, 0.9f - 0.17f * i, 0.45f);
        glTexCoord2f(1.93f * s + 0.031f, 0.017f);
        glVertex2f(x - 0.79f + 1.57f * s, y - 0.353f + 0.05f * i);
        if (unsigned_bytes)
            glColor3ub((GLubyte)(30 * i), 200, (GLubyte)(250 - 40 * i));
        else
            glColor3f(0.8f - 0.11f * i, 0.25f + 0.1f * i, 0.7f);
        glTexCoord2f(1.93f * s + 0.031f, 0.973f);
        glVertex2f(x - 0.79f + 1.57f * s, y + 0.347f - 0.03f * i);
    }
    glEnd();
}

int main(void) {
    GLuint tex;
    int i, j;
    static const GLfloat light_pos[] = {0.3f, 0.4f, 1.0f, 0.0f};
    static const GLfloat specular[] = {0.6f, 0.6f, 0.6f, 1.0f};
    for (i = 0; i < 8; i++)
        for (j = 0; j < 8; j++) {
            GLubyte v = ((i / 2 + j / 2) % 2) ? 255 : 90;
            checker[(i * 8 + j) * 4 + 0] = v;
            checker[(i * 8 + j) * 4 + 1] = (GLubyte)(255 - i * 20);
            checker[(i * 8 + j) * 4 + 2] = v;
            checker[(i * 8 + j) * 4 + 3] = (GLubyte)(j < 4 ? 255 : 100);
        }
    legacy_open();
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, 8, 8, 0, GL_RGBA, GL_UNSIGNED_BYTE, checker);

    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-1.6, 1.6, -1.2, 1.2, -2.0, 2.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();

    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    /* lit: the color tracks ambient and diffuse per vertex, smooth */
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 20.0f);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    glShadeModel(GL_SMOOTH);
    strip(-0.75f, 0.5f, 1);
    glDisable(GL_COLOR_MATERIAL);
    glDisable(GL_LIGHTING);
    /* unlit, flat: the provoking vertex's color, modulated */
    glShadeModel(GL_FLAT);
    strip(0.75f, 0.5f, 0);
    /* decal over smooth per-vertex colors */
    glShadeModel(GL_SMOOTH);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_DECAL);
    strip(0.0f, -0.55f, 1);
    glDisable(GL_TEXTURE_2D);
    legacy_swap();
    legacy_close();
    return 0;
}
