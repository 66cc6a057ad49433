/* Client arrays (glVertexPointer, glNormalPointer, glColorPointer,
 * glTexCoordPointer), glInterleavedArrays, glDrawArrays, glDrawElements,
 * glDrawRangeElements, and buffer objects (glBufferData, glBufferSubData) for
 * vertices and indices. One frame. */
#include "legacy.h"

static const GLfloat positions[] = {-0.5f, -0.5f, 0.0f, 0.5f, -0.5f, 0.0f,
                                    0.5f,  0.5f,  0.0f, -0.5f, 0.5f, 0.0f};
static const GLfloat normals[] = {0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f,
                                  0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f};
static const GLubyte colors[] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 0, 255};
static const GLfloat texcoords[] = {0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f, 0.0f, 1.0f};
static const GLushort quad_indices[] = {0, 1, 2, 0, 2, 3};
/* GL_C4F_N3F_V3F: r g b a, nx ny nz, x y z */
static const GLfloat interleaved[] = {
    1.0f, 0.5f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f, -0.5f, -0.4f, 0.0f,
    0.0f, 0.5f, 1.0f, 1.0f, 0.0f, 0.0f, 1.0f, 0.5f,  -0.4f, 0.0f,
    0.5f, 1.0f, 0.5f, 1.0f, 0.0f, 0.0f, 1.0f, 0.0f,  0.5f,  0.0f};

int main(void) {
    static const GLfloat light_pos[] = {0.0f, 0.0f, 1.0f, 0.0f};
    static const GLfloat strip[] = {-0.5f, -0.3f, -0.5f, 0.3f, 0.0f, -0.3f,
                                    0.0f,  0.3f,  0.5f,  -0.3f, 0.5f, 0.3f};
    static const GLfloat replaced[] = {0.6f, 0.6f, 0.0f};
    static const GLuint tri_indices[] = {0, 4, 3};
    GLuint buffers[2];
    legacy_open();
    glClearColor(0.0f, 0.1f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-2.0, 2.0, -1.5, 1.5, -1.0, 1.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();

    /* separate client arrays, unlit, glDrawElements */
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, positions);
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, colors);
    glPushMatrix();
    glTranslatef(-1.3f, 0.8f, 0.0f);
    glDrawElements(GL_TRIANGLES, 6, GL_UNSIGNED_SHORT, quad_indices);
    glPopMatrix();
    glDisableClientState(GL_COLOR_ARRAY);

    /* lit, with normals and texture coordinates, glDrawArrays of a fan */
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glEnableClientState(GL_NORMAL_ARRAY);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glNormalPointer(GL_FLOAT, 0, normals);
    glTexCoordPointer(2, GL_FLOAT, 0, texcoords);
    glPushMatrix();
    glTranslatef(0.0f, 0.8f, 0.0f);
    glDrawArrays(GL_TRIANGLE_FAN, 0, 4);
    glPopMatrix();
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisable(GL_LIGHTING);

    /* glInterleavedArrays and glDrawRangeElements */
    glInterleavedArrays(GL_C4F_N3F_V3F, 0, interleaved);
    glPushMatrix();
    glTranslatef(1.3f, 0.8f, 0.0f);
    glDrawRangeElements(GL_TRIANGLES, 0, 2, 3, GL_UNSIGNED_SHORT, quad_indices);
    glPopMatrix();
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);

    /* buffer objects: a vertex buffer patched with glBufferSubData, an index buffer */
    glGenBuffers(2, buffers);
    glBindBuffer(GL_ARRAY_BUFFER, buffers[0]);
    glBufferData(GL_ARRAY_BUFFER, sizeof strip, strip, GL_STATIC_DRAW);
    glBufferSubData(GL_ARRAY_BUFFER, 4 * sizeof(GLfloat), sizeof replaced - sizeof(GLfloat),
                    replaced);
    glVertexPointer(2, GL_FLOAT, 0, (const GLvoid *)0);
    glColor3f(0.8f, 0.8f, 1.0f);
    glPushMatrix();
    glTranslatef(-1.0f, -0.8f, 0.0f);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 6);
    glPopMatrix();
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[1]);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, sizeof tri_indices, tri_indices, GL_STATIC_DRAW);
    glColor3f(1.0f, 0.4f, 0.4f);
    glPushMatrix();
    glTranslatef(1.0f, -0.8f, 0.0f);
    glDrawElements(GL_TRIANGLES, 3, GL_UNSIGNED_INT, (const GLvoid *)0);
    glPopMatrix();
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDeleteBuffers(2, buffers);
    legacy_swap();
    legacy_close();
    return 0;
}
