//! Coordinate frames in the types.
//!
//! Positions that cross module boundaries carry their frame: a `Point3<Odom>` cannot be added to
//! a `Point3<Sole>` by accident. Inside the kinematics the raw nalgebra vectors are used.
//!
//! Frames (REP 103: x forward, y left, z up, metres):
//! * [`Odom`]: fixed at the start pose, on the ground.
//! * [`Base`]: the robot's `base_link` (pelvis), kept upright and without yaw by the walker.
//! * [`Sole`]: a sole frame (`l_sole` / `r_sole`): the middle of the sole, on its ground plane.

use nalgebra::{Vector2 as RawVector2, Vector3};
use std::fmt;
use std::marker::PhantomData;
use std::ops::{Add, Sub};

/// Standard gravity [m/s^2], along -z of [`Odom`].
pub const GRAVITY: f64 = 9.80665;

/// The world frame: fixed at the start pose, on the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Odom;
/// The robot's `base_link` frame (pelvis).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Base;
/// A sole frame: middle of the sole, on its ground plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sole;

/// A point in frame `F`.
pub struct Point3<F> {
    pub coords: Vector3<f64>,
    frame: PhantomData<F>,
}

/// A free vector (difference of points, velocity, acceleration) in frame `F`.
pub struct Vector<F> {
    pub coords: Vector3<f64>,
    frame: PhantomData<F>,
}

macro_rules! framed_common {
    ($t:ident) => {
        impl<F> $t<F> {
            pub const fn new(x: f64, y: f64, z: f64) -> Self {
                Self {
                    coords: Vector3::new(x, y, z),
                    frame: PhantomData,
                }
            }
            pub const fn from_coords(coords: Vector3<f64>) -> Self {
                Self {
                    coords,
                    frame: PhantomData,
                }
            }
            pub fn x(&self) -> f64 {
                self.coords.x
            }
            pub fn y(&self) -> f64 {
                self.coords.y
            }
            pub fn z(&self) -> f64 {
                self.coords.z
            }
        }
        impl<F> Clone for $t<F> {
            fn clone(&self) -> Self {
                *self
            }
        }
        impl<F> Copy for $t<F> {}
        impl<F> PartialEq for $t<F> {
            fn eq(&self, other: &Self) -> bool {
                self.coords == other.coords
            }
        }
        impl<F> Default for $t<F> {
            fn default() -> Self {
                Self::from_coords(Vector3::zeros())
            }
        }
        impl<F> fmt::Debug for $t<F> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "{}<{}>({:.6}, {:.6}, {:.6})",
                    stringify!($t),
                    std::any::type_name::<F>()
                        .rsplit("::")
                        .next()
                        .unwrap_or("?"),
                    self.coords.x,
                    self.coords.y,
                    self.coords.z
                )
            }
        }
    };
}
framed_common!(Point3);
framed_common!(Vector);

impl<F> Sub for Point3<F> {
    type Output = Vector<F>;
    fn sub(self, rhs: Self) -> Vector<F> {
        Vector::from_coords(self.coords - rhs.coords)
    }
}
impl<F> Add<Vector<F>> for Point3<F> {
    type Output = Point3<F>;
    fn add(self, rhs: Vector<F>) -> Point3<F> {
        Point3::from_coords(self.coords + rhs.coords)
    }
}
impl<F> Sub<Vector<F>> for Point3<F> {
    type Output = Point3<F>;
    fn sub(self, rhs: Vector<F>) -> Point3<F> {
        Point3::from_coords(self.coords - rhs.coords)
    }
}
impl<F> Add for Vector<F> {
    type Output = Vector<F>;
    fn add(self, rhs: Self) -> Vector<F> {
        Vector::from_coords(self.coords + rhs.coords)
    }
}
impl<F> Sub for Vector<F> {
    type Output = Vector<F>;
    fn sub(self, rhs: Self) -> Vector<F> {
        Vector::from_coords(self.coords - rhs.coords)
    }
}

/// A point on the ground plane (x, y) of frame `F` (the ZMP, a centre of pressure).
pub struct Point2<F> {
    pub coords: RawVector2<f64>,
    frame: PhantomData<F>,
}

/// A free vector on the ground plane (x, y) of frame `F` (an offset, a difference of points).
pub struct Vector2<F> {
    pub coords: RawVector2<f64>,
    frame: PhantomData<F>,
}

macro_rules! framed_common_2d {
    ($t:ident) => {
        impl<F> $t<F> {
            pub const fn new(x: f64, y: f64) -> Self {
                Self {
                    coords: RawVector2::new(x, y),
                    frame: PhantomData,
                }
            }
            /// From raw `[x, y]` coordinates in frame `F`.
            pub const fn from_xy(xy: [f64; 2]) -> Self {
                Self::new(xy[0], xy[1])
            }
            /// The raw `[x, y]` coordinates.
            pub fn xy(&self) -> [f64; 2] {
                [self.coords.x, self.coords.y]
            }
            pub fn x(&self) -> f64 {
                self.coords.x
            }
            pub fn y(&self) -> f64 {
                self.coords.y
            }
        }
        impl<F> Clone for $t<F> {
            fn clone(&self) -> Self {
                *self
            }
        }
        impl<F> Copy for $t<F> {}
        impl<F> PartialEq for $t<F> {
            fn eq(&self, other: &Self) -> bool {
                self.coords == other.coords
            }
        }
        impl<F> Default for $t<F> {
            fn default() -> Self {
                Self::new(0.0, 0.0)
            }
        }
        impl<F> fmt::Debug for $t<F> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "{}<{}>({:.6}, {:.6})",
                    stringify!($t),
                    std::any::type_name::<F>()
                        .rsplit("::")
                        .next()
                        .unwrap_or("?"),
                    self.coords.x,
                    self.coords.y
                )
            }
        }
    };
}
framed_common_2d!(Point2);
framed_common_2d!(Vector2);

impl<F> Sub for Point2<F> {
    type Output = Vector2<F>;
    fn sub(self, rhs: Self) -> Vector2<F> {
        Vector2::new(self.coords.x - rhs.coords.x, self.coords.y - rhs.coords.y)
    }
}
impl<F> Add<Vector2<F>> for Point2<F> {
    type Output = Point2<F>;
    fn add(self, rhs: Vector2<F>) -> Point2<F> {
        Point2::new(self.coords.x + rhs.coords.x, self.coords.y + rhs.coords.y)
    }
}
impl<F> Point3<F> {
    /// The point's projection onto the ground plane (x, y) of the same frame.
    pub fn xy(&self) -> Point2<F> {
        Point2::new(self.coords.x, self.coords.y)
    }
}

/// Position, velocity and acceleration of a point in odom: a planned target (hip, sole), or
/// the base link's origin and the sole frames' origins the leg IK solves for (the walker keeps
/// the base upright and without yaw, and the feet flat, so none of them rotates).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    pub p: Point3<Odom>,
    pub v: Vector<Odom>,
    pub a: Vector<Odom>,
}

impl Motion {
    pub fn at_rest(p: Point3<Odom>) -> Motion {
        Motion {
            p,
            v: Vector::default(),
            a: Vector::default(),
        }
    }
}

/// A leg / foot side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
    /// +1 for left (towards +y), -1 for right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
    /// 0 for left, 1 for right: index into `[T; 2]` pairs.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which feet carry the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    Both,
    Single(Side),
}

impl Support {
    pub fn name(self) -> &'static str {
        match self {
            Support::Both => "both",
            Support::Single(s) => s.name(),
        }
    }
}
