/* Texture coordinate generation: a sphere-mapped chrome sphere (GL_SPHERE_MAP
 * on s and t), a cube map (six faces, glGenerateMipmap, a mipmap filter) on a
 * sphere with GL_REFLECTION_MAP on s, t and r and a texture matrix turning the
 * eye-space reflection, and a quad with GL_OBJECT_LINEAR s and GL_EYE_LINEAR t
 * (the eye plane given under a modelview, which GL carries into eye space). */
#include "legacy.h"

static GLubyte chrome[32 * 32 * 3];
static GLubyte faces[6][16 * 16 * 3];
static GLubyte stripes[8 * 8 * 3];

int main(void) {
    GLuint tex[3];
    GLUquadric *q;
    int i, j, f;
    static const GLfloat light_pos[] = {1.0f, 2.0f, 3.0f, 0.0f};
    static const GLfloat s_plane[] = {0.5f, 0.0f, 0.25f, 0.5f};
    static const GLfloat t_plane[] = {0.0f, 0.7f, 0.1f, 0.3f};
    for (i = 0; i < 32; i++)
        for (j = 0; j < 32; j++) {
            chrome[(i * 32 + j) * 3 + 0] = (GLubyte)(i * 8);
            chrome[(i * 32 + j) * 3 + 1] = (GLubyte)(((i / 4 + j / 4) % 2) ? 220 : 90);
            chrome[(i * 32 + j) * 3 + 2] = (GLubyte)(j * 8);
        }
    for (f = 0; f < 6; f++)
        for (i = 0; i < 16; i++)
            for (j = 0; j < 16; j++) {
                faces[f][(i * 16 + j) * 3 + 0] = (GLubyte)(40 * f + 20);
                faces[f][(i * 16 + j) * 3 + 1] = (GLubyte)(i * 16);
                faces[f][(i * 16 + j) * 3 + 2] = (GLubyte)(((i / 2 + j / 2) % 2) ? 250 : j * 8);
            }
    for (i = 0; i < 64; i++) {
        stripes[i * 3 + 0] = (GLubyte)((i % 8) * 30);
        stripes[i * 3 + 1] = (GLubyte)(255 - (i / 8) * 30);
        stripes[i * 3 + 2] = 128;
    }
    legacy_open();
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glGenTextures(3, tex);
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, 32, 32, 0, GL_RGB, GL_UNSIGNED_BYTE, chrome);
    glBindTexture(GL_TEXTURE_CUBE_MAP, tex[1]);
    for (f = 0; f < 6; f++)
        glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_RGB8, 16, 16, 0, GL_RGB,
                     GL_UNSIGNED_BYTE, faces[f]);
    glGenerateMipmap(GL_TEXTURE_CUBE_MAP);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D, tex[2]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, 8, 8, 0, GL_RGB, GL_UNSIGNED_BYTE, stripes);

    glClearColor(0.1f, 0.1f, 0.15f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(45.0, (double)WIDTH / HEIGHT, 1.0, 20.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    gluLookAt(0.3, 0.4, 6.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    q = gluNewQuadric();
    gluQuadricNormals(q, GLU_SMOOTH);

    /* chrome: sphere map, modulated by the lit white material */
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glTexGeni(GL_S, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);
    glTexGeni(GL_T, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);
    glEnable(GL_TEXTURE_GEN_S);
    glEnable(GL_TEXTURE_GEN_T);
    glPushMatrix();
    glTranslatef(-1.6f, 0.6f, 0.0f);
    gluSphere(q, 0.9, 24, 16);
    glPopMatrix();
    glDisable(GL_TEXTURE_GEN_S);
    glDisable(GL_TEXTURE_GEN_T);
    glDisable(GL_TEXTURE_2D);

    /* the cube map by reflection, the texture matrix rotating it */
    glEnable(GL_TEXTURE_CUBE_MAP);
    glBindTexture(GL_TEXTURE_CUBE_MAP, tex[1]);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    for (i = 0; i < 3; i++) {
        glTexGeni(GL_S + i, GL_TEXTURE_GEN_MODE, GL_REFLECTION_MAP);
        glEnable(GL_TEXTURE_GEN_S + i);
    }
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glRotatef(25.0f, 0.0f, 1.0f, 0.0f);
    glMatrixMode(GL_MODELVIEW);
    glPushMatrix();
    glTranslatef(1.6f, 0.6f, 0.0f);
    gluSphere(q, 0.9, 24, 16);
    glPopMatrix();
    for (i = 0; i < 3; i++)
        glDisable(GL_TEXTURE_GEN_S + i);
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glDisable(GL_TEXTURE_CUBE_MAP);

    /* object-linear s, eye-linear t (plane given under a rotated modelview) */
    glDisable(GL_LIGHTING);
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tex[2]);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glTexGeni(GL_S, GL_TEXTURE_GEN_MODE, GL_OBJECT_LINEAR);
    glTexGenfv(GL_S, GL_OBJECT_PLANE, s_plane);
    glPushMatrix();
    glRotatef(20.0f, 0.0f, 0.0f, 1.0f);
    glTexGeni(GL_T, GL_TEXTURE_GEN_MODE, GL_EYE_LINEAR);
    glTexGenfv(GL_T, GL_EYE_PLANE, t_plane);
    glPopMatrix();
    glEnable(GL_TEXTURE_GEN_S);
    glEnable(GL_TEXTURE_GEN_T);
    glColor3f(1.0f, 1.0f, 1.0f);
    glPushMatrix();
    glTranslatef(0.0f, -1.4f, 0.0f);
    glRotatef(-30.0f, 1.0f, 0.0f, 0.0f);
    glBegin(GL_QUADS);
    glVertex3f(-2.2f, -0.6f, 0.0f);
    glVertex3f(2.2f, -0.6f, 0.0f);
    glVertex3f(2.2f, 0.6f, 0.0f);
    glVertex3f(-2.2f, 0.6f, 0.0f);
    glEnd();
    glPopMatrix();
    glDisable(GL_TEXTURE_GEN_S);
    glDisable(GL_TEXTURE_GEN_T);
    glDisable(GL_TEXTURE_2D);
    gluDeleteQuadric(q);
    legacy_swap();
    legacy_close();
    return 0;
}
