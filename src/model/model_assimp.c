/* model loading via assimp: see include/dmgl/model.h */
typedef int dgi_model_placeholder;
