"""Controller pieces (funnel, surfaces, reaching laws, observer, command filter) and the controllers
assembled from them."""
