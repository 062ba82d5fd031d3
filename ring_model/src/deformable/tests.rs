//! The deformable terrain against closed forms.
