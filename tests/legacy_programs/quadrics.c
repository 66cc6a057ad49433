/* GLU quadrics (gluSphere, gluCylinder, gluDisk), a spotlight and an attenuated
 * positional light, linear fog, glPushAttrib around the fog state. One frame. */
#include "legacy.h"

int main(void) {
    static const GLfloat spot_pos[] = {-1.0f, 2.0f, 3.0f, 1.0f};
    static const GLfloat spot_dir[] = {0.3f, -0.6f, -1.0f};
    static const GLfloat spot_diffuse[] = {1.0f, 0.9f, 0.7f, 1.0f};
    static const GLfloat lamp_pos[] = {2.0f, 0.5f, 1.5f, 1.0f};
    static const GLfloat lamp_diffuse[] = {0.3f, 0.5f, 1.0f, 1.0f};
    static const GLfloat lamp_specular[] = {1.0f, 1.0f, 1.0f, 1.0f};
    static const GLfloat gold[] = {0.75164f, 0.60648f, 0.22648f, 1.0f};
    static const GLfloat white[] = {1.0f, 1.0f, 1.0f, 1.0f};
    static const GLfloat fog_color[] = {0.5f, 0.5f, 0.55f, 1.0f};
    GLUquadric *q;
    legacy_open();
    glClearColor(0.5f, 0.5f, 0.55f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glFrustum(-0.6, 0.6, -0.45, 0.45, 1.0, 30.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    gluLookAt(0.0, 1.0, 6.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);

    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, spot_pos);
    glLightfv(GL_LIGHT0, GL_SPOT_DIRECTION, spot_dir);
    glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0f);
    glLightf(GL_LIGHT0, GL_SPOT_EXPONENT, 8.0f);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, spot_diffuse);
    glEnable(GL_LIGHT1);
    glLightfv(GL_LIGHT1, GL_POSITION, lamp_pos);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, lamp_diffuse);
    glLightfv(GL_LIGHT1, GL_SPECULAR, lamp_specular);
    glLightf(GL_LIGHT1, GL_CONSTANT_ATTENUATION, 0.5f);
    glLightf(GL_LIGHT1, GL_LINEAR_ATTENUATION, 0.2f);
    glLightf(GL_LIGHT1, GL_QUADRATIC_ATTENUATION, 0.05f);
    glMaterialfv(GL_FRONT, GL_AMBIENT_AND_DIFFUSE, gold);
    glMaterialfv(GL_FRONT, GL_SPECULAR, white);
    glMaterialf(GL_FRONT, GL_SHININESS, 40.0f);

    glPushAttrib(GL_FOG_BIT | GL_ENABLE_BIT);
    glEnable(GL_FOG);
    glFogi(GL_FOG_MODE, GL_LINEAR);
    glFogf(GL_FOG_START, 4.0f);
    glFogf(GL_FOG_END, 12.0f);
    glFogfv(GL_FOG_COLOR, fog_color);

    q = gluNewQuadric();
    gluQuadricNormals(q, GLU_SMOOTH);
    glPushMatrix();
    glTranslatef(-1.2f, 0.0f, 0.0f);
    gluSphere(q, 1.0, 16, 12);
    glPopMatrix();
    glPushMatrix();
    glTranslatef(1.3f, -0.8f, -2.0f);
    glRotatef(-90.0f, 1.0f, 0.0f, 0.0f);
    gluCylinder(q, 0.6, 0.3, 1.8, 14, 3);
    glTranslatef(0.0f, 0.0f, 1.8f);
    gluDisk(q, 0.0, 0.3, 14, 1);
    glPopMatrix();
    glPopAttrib();
    gluDeleteQuadric(q);
    legacy_swap();
    legacy_close();
    return 0;
}
