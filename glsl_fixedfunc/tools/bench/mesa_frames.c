/* A minimal application drawing with Mesa's fixed-function pipeline, for the
 * benchmark (glsl_fixedfunc/tools/bench/outside.py compiles it with
 * gcc -O2 ... -lEGL -lGL into a cache folder and runs it in a process of its own).
 *
 * The frame benchmark's scene: one mesh (read from a binary file the benchmark
 * writes), a directional and a point light fixed in the world, the camera
 * orbiting the y axis 1 degree a frame at distance 3 and elevation 0.35 rad,
 * color (RGBA8) and depth (float) read back with glReadPixels every frame, as
 * an application without a window does it: an EGL context on Mesa's
 * surfaceless platform, a framebuffer object, client arrays (glVertexPointer,
 * glNormalPointer, glDrawElements).
 *
 *   mesa_frames MESH WIDTH HEIGHT CONFIG...
 *
 * MESH: "GFFM", uint32 vertex count n, uint32 index count m, float32 positions
 * (n x 3), float32 normals (n x 3), uint32 indices (m), little-endian.
 * CONFIG: "SHADE,LOCAL_VIEWER,TWO_SIDE,NORMALIZE,SCALE": SHADE flat or smooth,
 * LOCAL_VIEWER and TWO_SIDE 0 or 1 (glLightModeli), NORMALIZE none, normalize
 * (GL_NORMALIZE) or rescale (GL_RESCALE_NORMAL), SCALE the object's uniform
 * scale (glScalef, 1 for none).
 *
 * Then one line a frame on stdin, "FRAME CONFIG" (the frame number, the index
 * of a CONFIG): the frame is drawn and read back with that configuration's
 * state, and one line answers, the milliseconds from the glClear to the end of
 * the depth readback (CLOCK_MONOTONIC), followed by a checksum of the pixels
 * read (with MESA_FRAMES_DUMP set, the frame's color and depth are written to
 * that file, raw, bottom row first). "q" or the end of input ends the program. The first line printed is
 * "ready GL_RENDERER".
 */
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_CONFIGS 64

typedef struct {
    int flat, local_viewer, two_side, normalize; /* normalize: 0 none, 1 GL_NORMALIZE, 2 rescale */
    float scale;
} Config;

static void die(const char *what) {
    fprintf(stderr, "mesa_frames: %s\n", what);
    exit(1);
}

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static void parse_config(const char *s, Config *c) {
    char shade[16], norm[16];
    if (sscanf(s, "%15[a-z],%d,%d,%15[a-z],%f", shade, &c->local_viewer, &c->two_side, norm,
               &c->scale) != 5)
        die("bad CONFIG (SHADE,LOCAL_VIEWER,TWO_SIDE,NORMALIZE,SCALE)");
    c->flat = strcmp(shade, "flat") == 0;
    c->normalize = strcmp(norm, "normalize") == 0 ? 1 : strcmp(norm, "rescale") == 0 ? 2 : 0;
}

/* gluLookAt with the target at the origin and +y up, as a column-major matrix */
static void look_at(const double e[3], float m[16]) {
    double f[3] = {-e[0], -e[1], -e[2]}, up[3] = {0, 1, 0}, s[3], u[3], n;
    n = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int i = 0; i < 3; i++) f[i] /= n;
    s[0] = f[1] * up[2] - f[2] * up[1];
    s[1] = f[2] * up[0] - f[0] * up[2];
    s[2] = f[0] * up[1] - f[1] * up[0];
    n = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int i = 0; i < 3; i++) s[i] /= n;
    u[0] = s[1] * f[2] - s[2] * f[1];
    u[1] = s[2] * f[0] - s[0] * f[2];
    u[2] = s[0] * f[1] - s[1] * f[0];
    float r[16] = {(float)s[0], (float)u[0], (float)-f[0], 0, (float)s[1], (float)u[1],
                   (float)-f[1], 0, (float)s[2], (float)u[2], (float)-f[2], 0,
                   (float)-(s[0] * e[0] + s[1] * e[1] + s[2] * e[2]),
                   (float)-(u[0] * e[0] + u[1] * e[1] + u[2] * e[2]),
                   (float)(f[0] * e[0] + f[1] * e[1] + f[2] * e[2]), 1};
    memcpy(m, r, sizeof r);
}

int main(int argc, char **argv) {
    if (argc < 5) die("usage: mesa_frames MESH WIDTH HEIGHT CONFIG...");
    int width = atoi(argv[2]), height = atoi(argv[3]), nconfigs = argc - 4;
    if (width <= 0 || height <= 0 || nconfigs > MAX_CONFIGS) die("bad size or too many configs");
    Config configs[MAX_CONFIGS];
    for (int i = 0; i < nconfigs; i++) parse_config(argv[4 + i], &configs[i]);

    /* the mesh */
    FILE *fp = fopen(argv[1], "rb");
    if (!fp) die("cannot open the mesh");
    char magic[4];
    uint32_t nv, ni;
    if (fread(magic, 1, 4, fp) != 4 || memcmp(magic, "GFFM", 4) || fread(&nv, 4, 1, fp) != 1 ||
        fread(&ni, 4, 1, fp) != 1)
        die("not a mesh file");
    float *pos = malloc(nv * 12u), *nrm = malloc(nv * 12u);
    uint32_t *idx = malloc(ni * 4u);
    if (!pos || !nrm || !idx || fread(pos, 12, nv, fp) != nv || fread(nrm, 12, nv, fp) != nv ||
        fread(idx, 4, ni, fp) != ni)
        die("short mesh file");
    fclose(fp);

    /* an EGL context on the surfaceless platform, drawing into a framebuffer object */
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get_display) die("no eglGetPlatformDisplayEXT");
    EGLDisplay dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, NULL, NULL)) die("eglInitialize failed");
    if (!eglBindAPI(EGL_OPENGL_API)) die("eglBindAPI failed");
    EGLint attrs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, attrs, &config, 1, &n) || n < 1) die("no EGL config");
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, NULL);
    if (ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
        die("no context");
    PFNGLGENFRAMEBUFFERSPROC gen_fb = (void *)eglGetProcAddress("glGenFramebuffers");
    PFNGLBINDFRAMEBUFFERPROC bind_fb = (void *)eglGetProcAddress("glBindFramebuffer");
    PFNGLGENRENDERBUFFERSPROC gen_rb = (void *)eglGetProcAddress("glGenRenderbuffers");
    PFNGLBINDRENDERBUFFERPROC bind_rb = (void *)eglGetProcAddress("glBindRenderbuffer");
    PFNGLRENDERBUFFERSTORAGEPROC rb_storage = (void *)eglGetProcAddress("glRenderbufferStorage");
    PFNGLFRAMEBUFFERRENDERBUFFERPROC fb_rb = (void *)eglGetProcAddress("glFramebufferRenderbuffer");
    GLuint fb, rb[2];
    gen_fb(1, &fb);
    bind_fb(GL_FRAMEBUFFER, fb);
    gen_rb(2, rb);
    bind_rb(GL_RENDERBUFFER, rb[0]);
    rb_storage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    fb_rb(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    bind_rb(GL_RENDERBUFFER, rb[1]);
    rb_storage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    fb_rb(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);

    /* the state that stays: depth test, lights' colors, the material, the arrays */
    glViewport(0, 0, width, height);
    glClearColor(0.1f, 0.1f, 0.15f, 1.0f);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_LIGHT1);
    const GLfloat ambient[] = {0.05f, 0.05f, 0.05f, 1}, d0[] = {0.8f, 0.8f, 0.8f, 1},
                  s0[] = {0.6f, 0.6f, 0.6f, 1}, d1[] = {0.6f, 0.6f, 0.6f, 1},
                  s1[] = {0.4f, 0.4f, 0.4f, 1}, red[] = {0.8f, 0.3f, 0.2f, 1},
                  spec[] = {0.5f, 0.5f, 0.5f, 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, d0);
    glLightfv(GL_LIGHT0, GL_SPECULAR, s0);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, d1);
    glLightfv(GL_LIGHT1, GL_SPECULAR, s1);
    glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, red);
    glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, red);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, spec);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 30.0f);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, pos);
    glNormalPointer(GL_FLOAT, 0, nrm);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    double near = 0.5, far = 10.0, ymax = near * tan(45.0 * M_PI / 360.0);
    glFrustum(-ymax * width / height, ymax * width / height, -ymax, ymax, near, far);
    glMatrixMode(GL_MODELVIEW);

    unsigned char *color = malloc((size_t)width * height * 4);
    float *depth = malloc((size_t)width * height * 4);
    if (!color || !depth) die("out of memory");
    printf("ready %s\n", (const char *)glGetString(GL_RENDERER));
    fflush(stdout);

    const double s = 1.0 / sqrt(3.0);
    const GLfloat p0[] = {(float)s, (float)s, (float)s, 0}, p1[] = {2, 2, 2, 1};
    char line[64];
    while (fgets(line, sizeof line, stdin)) {
        int frame, which;
        if (line[0] == 'q' || sscanf(line, "%d %d", &frame, &which) != 2) break;
        if (which < 0 || which >= nconfigs) die("no such CONFIG");
        const Config *c = &configs[which];
        double t0 = now_ms();
        glShadeModel(c->flat ? GL_FLAT : GL_SMOOTH);
        glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, c->local_viewer);
        glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, c->two_side);
        (c->normalize == 1 ? glEnable : glDisable)(GL_NORMALIZE);
        (c->normalize == 2 ? glEnable : glDisable)(GL_RESCALE_NORMAL);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        double a = frame * M_PI / 180.0, r = 3.0 * cos(0.35);
        double eye[3] = {r * sin(a), 3.0 * sin(0.35), r * cos(a)};
        float view[16];
        look_at(eye, view);
        glLoadMatrixf(view);
        glLightfv(GL_LIGHT0, GL_POSITION, p0); /* fixed in the world: after the view */
        glLightfv(GL_LIGHT1, GL_POSITION, p1);
        if (c->scale != 1.0f) glScalef(c->scale, c->scale, c->scale);
        glDrawElements(GL_TRIANGLES, (GLsizei)ni, GL_UNSIGNED_INT, idx);
        glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, color);
        glReadPixels(0, 0, width, height, GL_DEPTH_COMPONENT, GL_FLOAT, depth);
        double ms = now_ms() - t0;
        unsigned long sum = 0;
        for (size_t k = 0; k < (size_t)width * height * 4; k += 4093) sum += color[k];
        const char *dump = getenv("MESA_FRAMES_DUMP"); /* raw RGBA then depth, bottom row first */
        if (dump) {
            FILE *out = fopen(dump, "wb");
            if (!out || fwrite(color, 4, (size_t)width * height, out) != (size_t)width * height ||
                fwrite(depth, 4, (size_t)width * height, out) != (size_t)width * height)
                die("cannot write MESA_FRAMES_DUMP");
            fclose(out);
        }
        printf("%.4f %lu\n", ms, sum);
        fflush(stdout);
    }
    return 0;
}
