/* Display lists: a list that sets state (material, light), nested lists
 * (glCallList inside glNewList), glCallLists with glListBase and byte offsets,
 * GL_COMPILE_AND_EXECUTE; color material (glColorMaterial). Flat shading. */
#include "legacy.h"

static void square(float x, float y, float s) {
    glBegin(GL_QUADS);
    glNormal3f(0.0f, 0.0f, 1.0f);
    glVertex2f(x - s, y - s);
    glVertex2f(x + s, y - s);
    glVertex2f(x + s, y + s);
    glVertex2f(x - s, y + s);
    glEnd();
}

int main(void) {
    static const GLfloat light_pos[] = {0.5f, 1.0f, 2.0f, 0.0f};
    static const GLfloat green[] = {0.2f, 0.7f, 0.3f, 1.0f};
    static const GLubyte order[] = {0, 2, 1};
    GLuint base;
    legacy_open();
    base = glGenLists(4);

    /* base + 0: state only */
    glNewList(base, GL_COMPILE);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE, green);
    glShadeModel(GL_FLAT);
    glEndList();
    /* base + 1: a triangle */
    glNewList(base + 1, GL_COMPILE);
    glBegin(GL_TRIANGLES);
    glNormal3f(0.0f, 0.0f, 1.0f);
    glVertex2f(-0.4f, -0.4f);
    glVertex2f(0.4f, -0.4f);
    glVertex2f(0.0f, 0.4f);
    glEnd();
    glTranslatef(1.0f, 0.0f, 0.0f);
    glEndList();
    /* base + 2: nested, calls base + 1 twice with a colour change between */
    glNewList(base + 2, GL_COMPILE);
    glColor3f(0.9f, 0.2f, 0.2f);
    glCallList(base + 1);
    glColor3f(0.2f, 0.2f, 0.9f);
    glCallList(base + 1);
    glEndList();

    glClearColor(0.05f, 0.05f, 0.05f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-2.0, 2.0, -1.5, 1.5, -1.0, 1.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();

    glCallList(base);
    glPushMatrix();
    glTranslatef(-1.5f, 0.8f, 0.0f);
    glCallList(base + 1); /* lit with the list's green material */
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glCallList(base + 2); /* nested: red, then blue */
    glPopMatrix();

    /* base + 3 compiled and executed at once */
    glNewList(base + 3, GL_COMPILE_AND_EXECUTE);
    glColor3f(0.9f, 0.9f, 0.2f);
    square(-1.2f, -0.7f, 0.3f);
    glEndList();

    glPushMatrix();
    glTranslatef(-0.5f, -0.7f, 0.0f);
    glListBase(base + 1);
    glCallLists(3, GL_UNSIGNED_BYTE, order); /* base+1, base+3, base+2 */
    glPopMatrix();
    glDisable(GL_COLOR_MATERIAL);
    legacy_swap();
    glDeleteLists(base, 4);
    legacy_close();
    return 0;
}
