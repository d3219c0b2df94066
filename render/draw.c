/* draw.c - the GL drawing of the floor, the obstacles and the carts. */
#include <math.h>
#include <string.h>

#include "context_priv.h"

void render_robot_color(int i, float c[3])
{
    /* Distinct hues, none of them the red kept for contacts and laser hits. */
    static const float palette[8][3] = {
        {0.16f, 0.45f, 0.78f}, {0.93f, 0.55f, 0.13f}, {0.10f, 0.62f, 0.55f}, {0.55f, 0.35f, 0.75f},
        {0.55f, 0.60f, 0.15f}, {0.85f, 0.45f, 0.65f}, {0.55f, 0.40f, 0.25f}, {0.40f, 0.50f, 0.60f},
    };
    memcpy(c, palette[i % 8], sizeof palette[0]);
}

static void set_lighting(const render_glfn *gl, bool on)
{
    if (!on) {
        gl->Disable(GL_LIGHTING);
        return;
    }
    /* Grey, so the same in the framebuffer's swapped channel order (RENDER_GL_SWAP_RB). */
    static const GLfloat ambient[4] = {0.38f, 0.38f, 0.38f, 1.0f};
    static const GLfloat diffuse[4] = {0.68f, 0.68f, 0.68f, 1.0f};
    /* A directional light from the south-east, high up; set in world coordinates. */
    static const GLfloat dir[4] = {0.35f, -0.45f, 0.82f, 0.0f};
    gl->LightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    gl->Lightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
    gl->Lightfv(GL_LIGHT0, GL_POSITION, dir);
    gl->Enable(GL_LIGHT0);
    gl->ColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    gl->Enable(GL_COLOR_MATERIAL);
    gl->Enable(GL_NORMALIZE);
    gl->Enable(GL_LIGHTING);
}

/* Grid lines are long quads: four clip planes keep them on the floor. */
static void draw_grid(const render_glfn *gl, const render_scene *s, const world_floor *fl)
{
    if (!s->grid.count)
        return;
    const GLdouble planes[4][4] = {
        {1, 0, 0, -fl->min.x}, {-1, 0, 0, fl->max.x}, {0, 1, 0, -fl->min.y}, {0, -1, 0, fl->max.y}};
    for (int i = 0; i < 4; i++) {
        gl->ClipPlane(GL_CLIP_PLANE0 + (GLenum)i, planes[i]);
        gl->Enable(GL_CLIP_PLANE0 + (GLenum)i);
    }
    render_batch_draw(gl, &s->grid);
    for (int i = 0; i < 4; i++)
        gl->Disable(GL_CLIP_PLANE0 + (GLenum)i);
}

/* One wheel: at (x, y) of the robot frame, its axle at height r, steered and spun. */
static void draw_wheel(const render_glfn *gl, const render_scene *s, double x, double y,
                       double r, double width, double steer, double spin)
{
    double m[16], spinm[16], scale[16];
    render_mat_pose(m, x, y, r, steer);
    double c = cos(spin), sn = sin(spin);
    /* Spin about the axle (y): positive rolls the wheel forward. */
    double sp[16] = {c, 0, -sn, 0, 0, 1, 0, 0, sn, 0, c, 0, 0, 0, 0, 1};
    double sc[16] = {r, 0, 0, 0, 0, width, 0, 0, 0, 0, r, 0, 0, 0, 0, 1};
    memcpy(spinm, sp, sizeof sp);
    memcpy(scale, sc, sizeof sc);
    render_mat_mul(m, m, spinm);
    render_mat_mul(m, m, scale);
    gl->PushMatrix();
    gl->MultMatrixd(m);
    render_batch_draw(gl, &s->wheel);
    gl->PopMatrix();
}

static void draw_robot(render_context *rc, int i, const render_robot_state *st, bool plan)
{
    const render_glfn *gl = &rc->gl->gl;
    const world_robot_type *t = &rc->w->types[rc->w->robots[i].type];
    const world_chassis_def *ch = &t->chassis;
    const render_type_geom *g = &rc->scene.types[rc->w->robots[i].type];
    double pose[16];
    render_mat_pose(pose, st->x, st->y, 0.0, st->yaw);
    gl->PushMatrix();
    gl->MultMatrixd(pose);

    set_lighting(gl, !plan);
    double rt = 0.5 * ch->rear_track, kt = 0.5 * ch->kingpin_track, ko = ch->knuckle_offset;
    draw_wheel(gl, &rc->scene, 0.0, rt, ch->rear_left_wheel_radius, ch->wheel_width,
               0.0, st->wheel_angle[RENDER_WHEEL_RL]);
    draw_wheel(gl, &rc->scene, 0.0, -rt, ch->rear_right_wheel_radius, ch->wheel_width,
               0.0, st->wheel_angle[RENDER_WHEEL_RR]);
    /* Front wheels sit knuckle_offset outboard of their kingpins and turn about them. */
    double sl = st->steer_left, sr = st->steer_right;
    draw_wheel(gl, &rc->scene, ch->wheelbase - ko * sin(sl), kt + ko * cos(sl),
               ch->front_wheel_radius, ch->wheel_width, sl, st->wheel_angle[RENDER_WHEEL_FL]);
    draw_wheel(gl, &rc->scene, ch->wheelbase + ko * sin(sr), -kt - ko * cos(sr),
               ch->front_wheel_radius, ch->wheel_width, sr, st->wheel_angle[RENDER_WHEEL_FR]);

    float c[3];
    render_robot_color(i, c);
    /* Translucent, so that the wheels show through; culling keeps one layer per pixel. */
    gl->Enable(GL_BLEND);
    gl->Enable(GL_CULL_FACE);
    render_gl_color(gl, c[0], c[1], c[2], plan ? 0.6f : 0.7f);
    render_batch_draw(gl, &g->chassis);
    gl->Disable(GL_CULL_FACE);
    gl->Disable(GL_BLEND);
    set_lighting(gl, false);
    render_gl_color(gl, 0.95f, 0.95f, 0.95f, 1.0f);
    render_batch_draw(gl, &g->arrow);
    render_gl_color(gl, 0.08f, 0.08f, 0.1f, 1.0f);
    render_batch_draw(gl, &g->outline);
    gl->PopMatrix();
}

void render_draw_scene(render_context *rc, const render_job *job)
{
    const render_glfn *gl = &rc->gl->gl;
    const render_camera *cam = &job->cam;
    bool plan = cam->ortho;
    gl->Viewport(0, 0, rc->def.width, rc->def.height);
    render_gl_clear_color(gl, 0.13f, 0.14f, 0.16f, 1.0f);
    gl->ClearDepth(1.0);
    gl->DepthMask(GL_TRUE);
    gl->ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    /* Blending must not touch alpha: frames stay opaque (cairo and PNG rely on it). */
    gl->ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);
    gl->MatrixMode(GL_PROJECTION);
    gl->LoadMatrixd(cam->proj);
    gl->MatrixMode(GL_MODELVIEW);
    gl->LoadMatrixd(cam->mv);
    gl->ShadeModel(GL_SMOOTH);
    /* No dithering: the same pixels from every backend and colour-buffer format. */
    gl->Disable(GL_DITHER);
    gl->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl->Disable(GL_BLEND);
    gl->Disable(GL_CULL_FACE);
    gl->LineWidth(1.0f);

    /* The floor's layers, painted in order, under everything. */
    gl->Disable(GL_DEPTH_TEST);
    set_lighting(gl, !plan);
    render_batch_draw(gl, &rc->scene.floor);
    render_batch_draw(gl, &rc->scene.regions);
    draw_grid(gl, &rc->scene, &rc->w->floor);
    render_batch_draw(gl, &rc->scene.transponders);

    gl->Enable(GL_DEPTH_TEST);
    gl->DepthFunc(GL_LESS);
    if (plan) {
        set_lighting(gl, false);
        render_batch_draw(gl, &rc->scene.caps);
        gl->Disable(GL_DEPTH_TEST);
        render_batch_draw(gl, &rc->scene.outlines);
        gl->Enable(GL_DEPTH_TEST);
    } else {
        /* Obstacles are closed and wound outwards (world_mesh): their back faces are hidden,
           and culling them saves llvmpipe about 0.5 ms a chase frame and the odd edge
           pixel where a back face showed through. */
        gl->Enable(GL_CULL_FACE);
        render_batch_draw(gl, &rc->scene.obstacles);
        gl->Disable(GL_CULL_FACE);
    }
    for (int i = 0; i < job->nrobots; i++)
        draw_robot(rc, i, &job->robots[i], plan);

    if (job->sensors)
        render_sensor_draw(gl, &job->geom, plan);
    set_lighting(gl, false);
}
