/* A headless EGL pbuffer context with the legacy (compatibility) OpenGL API,
 * shared by the small programs of this folder. No GLUT, no window: trace them
 * with EGL_PLATFORM=surfaceless apitrace trace --api egl -o X.trace ./prog */
#ifndef LEGACY_H
#define LEGACY_H

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glu.h>
#include <stdio.h>
#include <stdlib.h>

#define WIDTH 96
#define HEIGHT 72

static EGLDisplay legacy_display;
static EGLSurface legacy_surface;

static void legacy_fail(const char *what) {
    fprintf(stderr, "%s failed (EGL error 0x%x)\n", what, (unsigned)eglGetError());
    exit(1);
}

/* Opens a WIDTH x HEIGHT pbuffer with RGBA8, depth 24 and stencil 8. */
static void legacy_open(void) {
    static const EGLint config_attribs[] = {
        EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
        EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
        EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8, EGL_NONE};
    static const EGLint surface_attribs[] = {EGL_WIDTH, WIDTH, EGL_HEIGHT, HEIGHT, EGL_NONE};
    EGLConfig config;
    EGLint count = 0;
    EGLContext context;
    legacy_display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (legacy_display == EGL_NO_DISPLAY || !eglInitialize(legacy_display, NULL, NULL))
        legacy_fail("eglInitialize");
    if (!eglChooseConfig(legacy_display, config_attribs, &config, 1, &count) || count < 1)
        legacy_fail("eglChooseConfig");
    if (!eglBindAPI(EGL_OPENGL_API))
        legacy_fail("eglBindAPI");
    legacy_surface = eglCreatePbufferSurface(legacy_display, config, surface_attribs);
    if (legacy_surface == EGL_NO_SURFACE)
        legacy_fail("eglCreatePbufferSurface");
    context = eglCreateContext(legacy_display, config, EGL_NO_CONTEXT, NULL);
    if (context == EGL_NO_CONTEXT)
        legacy_fail("eglCreateContext");
    if (!eglMakeCurrent(legacy_display, legacy_surface, legacy_surface, context))
        legacy_fail("eglMakeCurrent");
    glViewport(0, 0, WIDTH, HEIGHT);
}

/* Ends a frame: apitrace's frames end at each eglSwapBuffers. */
static void legacy_swap(void) {
    glFinish();
    eglSwapBuffers(legacy_display, legacy_surface);
}

static void legacy_close(void) {
    eglMakeCurrent(legacy_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglTerminate(legacy_display);
}

#endif
