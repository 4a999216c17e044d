use dewsph::surface::rodrigues::*;
use nalgebra::Vector3;
fn main(){
 let a = Vector3::new(0.5527706909986938, 0.12576365286412508, -0.619998086839547).normalize();
 let b0 = Vector3::new(0.0,0.0,-1.0);
 let b = (-a + b0*8.68842402803399e-7).normalize();
 let m = rotate_from_to(&a,&a,&b);
 let (k,t)=axis_angle_between(&a,&b);
 println!("{:e} k.a {:e} theta {}", (m-b).norm(), k.dot(&a), t);
}
