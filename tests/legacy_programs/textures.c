/* Textures with mipmaps: gluBuild2DMipmaps (traced as one glTexImage2D per
 * level), glTexImage2D per level by hand with GL_UNPACK_ALIGNMENT 1 on an RGB
 * image (rows of 6 and 3 bytes at levels 2 and 3), glTexSubImage2D, glTexParameter,
 * glTexEnv, glMultiTexCoord2f; two-sided lighting. */
#include "legacy.h"

static GLubyte checker[16 * 16 * 4];
static GLubyte level_rgb[4][8 * 8 * 3];
static GLubyte patch_rgb[3 * 3 * 3];

static void textured_quad(float x, float y, float s) {
    glBegin(GL_QUADS);
    glNormal3f(0.0f, 0.0f, 1.0f);
    glMultiTexCoord2f(GL_TEXTURE0, 0.0f, 0.0f);
    glVertex2f(x - s, y - s);
    glTexCoord2f(2.0f, 0.0f);
    glVertex2f(x + s, y - s);
    glTexCoord2f(2.0f, 2.0f);
    glVertex2f(x + s, y + s);
    glTexCoord2f(0.0f, 2.0f);
    glVertex2f(x - s, y + s);
    glEnd();
}

int main(void) {
    GLuint tex[2];
    int i, j, level, size;
    static const GLfloat front[] = {0.9f, 0.8f, 0.2f, 1.0f};
    static const GLfloat back[] = {0.2f, 0.4f, 0.9f, 1.0f};
    static const GLfloat light_pos[] = {0.0f, 0.0f, 1.0f, 0.0f};
    for (i = 0; i < 16; i++)
        for (j = 0; j < 16; j++) {
            GLubyte v = ((i / 4 + j / 4) % 2) ? 255 : 40;
            checker[(i * 16 + j) * 4 + 0] = v;
            checker[(i * 16 + j) * 4 + 1] = (GLubyte)(i * 16);
            checker[(i * 16 + j) * 4 + 2] = (GLubyte)(255 - v);
            checker[(i * 16 + j) * 4 + 3] = 255;
        }
    legacy_open();
    glGenTextures(2, tex);
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    gluBuild2DMipmaps(GL_TEXTURE_2D, GL_RGBA, 16, 16, GL_RGBA, GL_UNSIGNED_BYTE, checker);

    /* hand-made levels 8x8 .. 1x1 of an RGB image, tightly packed rows */
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glBindTexture(GL_TEXTURE_2D, tex[1]);
    for (level = 0, size = 8; size >= 1; level++, size /= 2) {
        for (i = 0; i < size * size; i++) {
            level_rgb[level][i * 3 + 0] = (GLubyte)(60 * level + 20);
            level_rgb[level][i * 3 + 1] = (GLubyte)((i % 3) * 100);
            level_rgb[level][i * 3 + 2] = (GLubyte)(200 - 40 * level);
        }
        glTexImage2D(GL_TEXTURE_2D, level, GL_RGB, size, size, 0, GL_RGB, GL_UNSIGNED_BYTE,
                     level_rgb[level]);
    }
    /* a 3x3 patch of level 0 at (2, 5): rows of 9 bytes, unpadded at alignment 1 */
    for (i = 0; i < 9; i++) {
        patch_rgb[i * 3 + 0] = 255;
        patch_rgb[i * 3 + 1] = (GLubyte)(i * 25);
        patch_rgb[i * 3 + 2] = 0;
    }
    glTexSubImage2D(GL_TEXTURE_2D, 0, 2, 5, 3, 3, GL_RGB, GL_UNSIGNED_BYTE, patch_rgb);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);

    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(50.0, (double)WIDTH / HEIGHT, 0.5, 20.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    gluLookAt(0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);

    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    glMaterialfv(GL_FRONT, GL_AMBIENT_AND_DIFFUSE, front);
    glMaterialfv(GL_BACK, GL_AMBIENT_AND_DIFFUSE, back);

    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glPushMatrix();
    glTranslatef(-0.9f, 0.0f, 0.0f);
    glRotatef(60.0f, 1.0f, 0.0f, 0.0f);
    textured_quad(0.0f, 0.0f, 0.7f);
    glPopMatrix();
    glBindTexture(GL_TEXTURE_2D, tex[1]);
    glPushMatrix();
    glTranslatef(0.9f, 0.0f, 0.0f);
    glRotatef(150.0f, 0.0f, 1.0f, 0.0f); /* shows the back face, lit with the back material */
    textured_quad(0.0f, 0.0f, 0.7f);
    glPopMatrix();
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    glPushMatrix();
    glTranslatef(0.0f, -1.1f, 0.0f);
    textured_quad(0.0f, 0.0f, 0.3f);
    glPopMatrix();
    glDisable(GL_TEXTURE_2D);
    legacy_swap();
    legacy_close();
    return 0;
}
