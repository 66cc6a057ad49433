/* A long trace for the streaming test: FRAMES frames of one glBegin/glEnd with
 * many small triangles, about 10^6 calls in all. Not ported; read in part. */
#include "legacy.h"

#define FRAMES 100
#define TRIANGLES 1500

int main(void) {
    int frame, i;
    legacy_open();
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(0.0, WIDTH, 0.0, HEIGHT, -1.0, 1.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    for (frame = 0; frame < FRAMES; frame++) {
        glClearColor(0.0f, 0.0f, (GLfloat)frame / FRAMES, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT);
        glBegin(GL_TRIANGLES);
        for (i = 0; i < TRIANGLES; i++) {
            GLfloat x = (GLfloat)(i % WIDTH), y = (GLfloat)((i / WIDTH) * 4 % HEIGHT);
            glColor3f((GLfloat)(i % 7) / 7.0f, (GLfloat)frame / FRAMES, 0.5f);
            glVertex2f(x, y);
            glVertex2f(x + 2.0f, y);
            glVertex2f(x + 1.0f, y + 2.0f);
        }
        glEnd();
        legacy_swap();
    }
    legacy_close();
    return 0;
}
