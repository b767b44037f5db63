/* chairlift_bullet.h -- a thin extern "C" layer over Bullet's btMultiBodyDynamicsWorld.
 *
 * Mechanism only, no policy: shapes, rigid bodies, multibodies with revolute /
 * prismatic / fixed links, joint motors with an impulse limit, joint limits,
 * friction, stepping and a contact query.  Every function validates its handles
 * and returns a negative CL_ERR_* code instead of touching invalid memory.
 *
 * Poses are 7 doubles: x y z qx qy qz qw (Bullet's quaternion order).
 * Built against the double-precision Bullet (pkg-config bullet-float64), so
 * btScalar == double and the arrays below are passed straight through.
 */
#ifndef CHAIRLIFT_BULLET_H
#define CHAIRLIFT_BULLET_H

#ifdef __cplusplus
extern "C" {
#endif

#define CL_OK 0
#define CL_ERR_BAD_WORLD -1
#define CL_ERR_BAD_HANDLE -2
#define CL_ERR_BAD_ARGUMENT -3
#define CL_ERR_STATE -4
#define CL_ERR_ALLOC -5

#define CL_JOINT_FIXED 0
#define CL_JOINT_REVOLUTE 1
#define CL_JOINT_PRISMATIC 2

/* doubles per contact point returned by cl_contacts */
#define CL_CONTACT_STRIDE 11

typedef struct ClWorld ClWorld;

int cl_scalar_size(void);

ClWorld* cl_world_new(void);
void cl_world_free(ClWorld* w);
int cl_world_set_gravity(ClWorld* w, double gx, double gy, double gz);
int cl_world_set_solver_iterations(ClWorld* w, int iterations);
/* n_steps fixed steps of dt seconds each */
int cl_world_step(ClWorld* w, double dt, int n_steps);

/* shapes: return shape id >= 0 */
int cl_shape_box(ClWorld* w, double hx, double hy, double hz, double margin);
int cl_shape_cylinder_z(ClWorld* w, double radius, double half_height, double margin);
int cl_shape_convex_hull(ClWorld* w, const double* xyz, int n_points, double margin);
int cl_shape_plane(ClWorld* w, double nx, double ny, double nz, double offset);
int cl_shape_compound(ClWorld* w, const int* children, const double* poses, int n_children);

/* rigid bodies: return object id >= 0. mass 0 = static. The body frame is its
 * centre of mass with principal axes; inertia is the diagonal in that frame. */
int cl_rigid_new(ClWorld* w, int shape, double mass, const double* inertia3, const double* pose7);
int cl_rigid_pose(ClWorld* w, int object, double* pose7);
int cl_rigid_velocity(ClWorld* w, int object, double* lin3, double* ang3);

/* multibodies: return multibody id >= 0 */
int cl_mb_new(ClWorld* w, int n_links, double base_mass, const double* base_inertia3, int fixed_base,
              const double* base_pose7);
int cl_mb_setup_link(ClWorld* w, int mb, int link, int joint_kind, double mass, const double* inertia3,
                     int parent, const double* rot_parent_to_this4, const double* axis3,
                     const double* parent_com_to_pivot3, const double* pivot_to_com3);
/* link -1 = base. Returns object id. One collider per link (use a compound). */
int cl_mb_add_collider(ClWorld* w, int mb, int link, int shape);
int cl_mb_finalize(ClWorld* w, int mb);
int cl_mb_set_joint_position(ClWorld* w, int mb, int link, double q);
int cl_mb_joint_state(ClWorld* w, int mb, int link, double* q, double* qd);
int cl_mb_link_pose(ClWorld* w, int mb, int link, double* pose7);
int cl_mb_set_damping(ClWorld* w, int mb, double linear, double angular);
/* returns motor id >= 0 */
int cl_mb_add_motor(ClWorld* w, int mb, int link, double max_impulse);
int cl_motor_set(ClWorld* w, int motor, double position, double kp, double velocity, double kd,
                 double max_impulse);
int cl_motor_applied_impulse(ClWorld* w, int motor, double* impulse);
int cl_mb_add_joint_limit(ClWorld* w, int mb, int link, double lower, double upper);

int cl_object_set_friction(ClWorld* w, int object, double friction);
/* Torsional (spinning) friction about the contact normal, as a length: the
 * torque limit per contact point is this times its normal force. Bullet
 * multiplies the values of the two objects, like the Coulomb coefficients. */
int cl_object_set_spinning_friction(ClWorld* w, int object, double torsion_length);

/* Contact points between objects a and b (both object ids) after the last step.
 * Per point CL_CONTACT_STRIDE doubles: p_on_a[3], p_on_b[3], normal[3] (unit, from
 * b toward a), normal impulse of the last step (N s), distance (m, < 0 = overlap).
 * Writes at most max_points, returns the number of points found. */
int cl_contacts(ClWorld* w, int a, int b, double* out, int max_points);

#ifdef __cplusplus
}
#endif
#endif
