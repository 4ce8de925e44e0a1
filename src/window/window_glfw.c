/* GLFW window contexts */
typedef int dgi_window_placeholder;
