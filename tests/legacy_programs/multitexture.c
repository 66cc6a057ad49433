/* Texture units: a base texture on unit 0 and a luminance lightmap on unit 1
 * combined with GL_COMBINE (modulate, GL_RGB_SCALE 2), each unit reading its
 * own client array (glClientActiveTexture + glTexCoordPointer), then both
 * reading one array; glMultiTexCoord2f per unit in immediate mode with
 * GL_COMBINE's interpolate and the environment color; unit 1's texture matrix
 * (glMatrixMode(GL_TEXTURE) on the active unit); an alpha texture blended over;
 * an intensity texture under GL_BLEND; GL_CLAMP with a border color. */
#include "legacy.h"

static GLubyte base[16 * 16 * 3];
static GLubyte light[8 * 8];
static GLubyte alpha[8 * 8];
static GLubyte inten[4 * 4];

static const GLfloat quad[] = {-1, -1, 1, -1, 1, 1, -1, 1};
static const GLfloat uv0[] = {0, 0, 2, 0, 2, 2, 0, 2};
static const GLfloat uv1[] = {0.1f, 0.1f, 0.9f, 0.1f, 0.9f, 0.9f, 0.1f, 0.9f};

static void combine_modulate2(void) {
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_MODULATE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_RGB, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_RGB, GL_TEXTURE);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, GL_REPLACE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_ALPHA, GL_PREVIOUS);
    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 2.0f);
}

int main(void) {
    GLuint tex[4];
    int i, j;
    static const GLfloat env_color[] = {0.2f, 0.6f, 0.9f, 0.5f};
    static const GLfloat border[] = {0.9f, 0.2f, 0.1f, 1.0f};
    for (i = 0; i < 16; i++)
        for (j = 0; j < 16; j++) {
            GLubyte v = ((i / 4 + j / 4) % 2) ? 230 : 60;
            base[(i * 16 + j) * 3 + 0] = v;
            base[(i * 16 + j) * 3 + 1] = (GLubyte)(i * 15);
            base[(i * 16 + j) * 3 + 2] = (GLubyte)(255 - v);
        }
    for (i = 0; i < 8; i++)
        for (j = 0; j < 8; j++) {
            int dx = i - 4, dy = j - 4;
            int l = 200 - 10 * (dx * dx + dy * dy);
            light[i * 8 + j] = (GLubyte)(l < 30 ? 30 : l);
            alpha[i * 8 + j] = (GLubyte)(((i + j) % 3) * 110);
        }
    for (i = 0; i < 16; i++)
        inten[i] = (GLubyte)(i * 17);
    legacy_open();
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glGenTextures(4, tex);
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, 16, 16, 0, GL_RGB, GL_UNSIGNED_BYTE, base);
    glBindTexture(GL_TEXTURE_2D, tex[1]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_LUMINANCE, 8, 8, 0, GL_LUMINANCE, GL_UNSIGNED_BYTE, light);
    glBindTexture(GL_TEXTURE_2D, tex[2]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_ALPHA8, 8, 8, 0, GL_ALPHA, GL_UNSIGNED_BYTE, alpha);
    glBindTexture(GL_TEXTURE_2D, tex[3]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_INTENSITY, 4, 4, 0, GL_LUMINANCE, GL_UNSIGNED_BYTE, inten);

    glClearColor(0.05f, 0.05f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-3.2, 3.2, -2.4, 2.4, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glColor3f(1.0f, 1.0f, 1.0f);

    /* unit 0: base, modulate; unit 1: lightmap, combine x2 with a texture matrix */
    glActiveTexture(GL_TEXTURE0);
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tex[0]);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glActiveTexture(GL_TEXTURE1);
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tex[1]);
    combine_modulate2();
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glTranslatef(0.5f, 0.5f, 0.0f);
    glRotatef(30.0f, 0.0f, 0.0f, 1.0f);
    glScalef(1.3f, 1.3f, 1.0f);
    glTranslatef(-0.5f, -0.5f, 0.0f);
    glMatrixMode(GL_MODELVIEW);

    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(2, GL_FLOAT, 0, quad);
    glClientActiveTexture(GL_TEXTURE0);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoordPointer(2, GL_FLOAT, 0, uv0);
    glClientActiveTexture(GL_TEXTURE1);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoordPointer(2, GL_FLOAT, 0, uv1);
    glPushMatrix();
    glTranslatef(-2.0f, 1.1f, 0.0f);
    glDrawArrays(GL_QUADS, 0, 4);
    glPopMatrix();
    /* both units read one array */
    glTexCoordPointer(2, GL_FLOAT, 0, uv0);
    glPushMatrix();
    glTranslatef(0.0f, 1.1f, 0.0f);
    glDrawArrays(GL_QUADS, 0, 4);
    glPopMatrix();
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glClientActiveTexture(GL_TEXTURE0);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);

    /* immediate mode, glMultiTexCoord per unit; unit 1 interpolates towards the
     * environment color by its texel */
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_INTERPOLATE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_RGB, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_RGB, GL_CONSTANT);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC2_RGB, GL_TEXTURE);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND2_RGB, GL_ONE_MINUS_SRC_COLOR);
    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 1.0f);
    glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, env_color);
    glPushMatrix();
    glTranslatef(2.0f, 1.1f, 0.0f);
    glBegin(GL_TRIANGLE_FAN);
    for (i = 0; i < 4; i++) {
        glMultiTexCoord2f(GL_TEXTURE0, uv0[2 * i], uv0[2 * i + 1]);
        glMultiTexCoord2f(GL_TEXTURE1, uv1[2 * i + 1], uv1[2 * i]);
        glVertex2f(quad[2 * i], quad[2 * i + 1]);
    }
    glEnd();
    glPopMatrix();
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glDisable(GL_TEXTURE_2D);
    glActiveTexture(GL_TEXTURE0);

    /* an alpha texture blended over the base (unit 0 alone, GL_REPLACE on alpha) */
    glBindTexture(GL_TEXTURE_2D, tex[2]);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glColor3f(1.0f, 0.8f, 0.2f);
    glPushMatrix();
    glTranslatef(-2.0f, -1.2f, 0.0f);
    glBegin(GL_QUADS);
    for (i = 0; i < 4; i++) { /* (off the texel edges, where nearest filters tie) */
        glTexCoord2f(uv0[2 * i] * 0.97f + 0.013f, uv0[2 * i + 1] * 0.97f + 0.021f);
        glVertex2f(quad[2 * i], quad[2 * i + 1]);
    }
    glEnd();
    glPopMatrix();
    glDisable(GL_BLEND);

    /* an intensity texture under GL_BLEND, clamped with a border */
    glBindTexture(GL_TEXTURE_2D, tex[3]);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_BLEND);
    glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, env_color);
    glColor3f(0.9f, 0.9f, 0.3f);
    glPushMatrix();
    glTranslatef(0.6f, -1.2f, 0.0f);
    glBegin(GL_QUADS);
    for (i = 0; i < 4; i++) {
        glTexCoord2f(uv0[2 * i] * 0.75f - 0.25f, uv0[2 * i + 1] * 0.75f - 0.25f);
        glVertex2f(quad[2 * i] * 1.4f, quad[2 * i + 1]);
    }
    glEnd();
    glPopMatrix();
    glDisable(GL_TEXTURE_2D);
    legacy_swap();
    legacy_close();
    return 0;
}
